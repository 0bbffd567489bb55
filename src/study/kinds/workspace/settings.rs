//! The checked settings of a workspace study: its `workspace` section (the
//! evaluator's [`WorkspaceSettings`]) and its `required_workspace` block.

use crate::study::StudyFileSchema;
use crate::workspace::required::RequiredWorkspace;
use crate::workspace::WorkspaceSettings;

/// The sections a workspace study reads.
pub(crate) const SECTIONS: &[&str] = &["workspace", "required_workspace"];

/// The settings of a workspace study.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkspaceStudySettings {
    /// The evaluator's settings (defaults when the section is absent).
    pub workspace: WorkspaceSettings,
    /// The task workspace each design must hold, when the study has one.
    pub required: Option<RequiredWorkspace>,
}

impl WorkspaceStudySettings {
    /// The settings of a study file whose sections are checked.
    pub(crate) fn from_file(file: &StudyFileSchema) -> Self {
        Self {
            workspace: file.workspace.clone().unwrap_or_default(),
            required: file.required_workspace.clone(),
        }
    }
}
