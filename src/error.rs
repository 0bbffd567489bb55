//! The library's one error type, and its mapping to an exit status.
//!
//! Every module error converts into [`Error`] (`?` works everywhere), I/O
//! errors carry the path they concern, and [`Error::exit_code`] decides the
//! process status from the variant alone: 2 for bad input (the user can fix
//! it), 1 for an internal failure.

use std::fmt;
use std::path::{Path, PathBuf};

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in the library. Input errors name the field,
/// the offending value and the allowed range, and where known the line of
/// the input file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A value is outside its allowed range.
    #[error("{}", fmt_invalid(field, value, allowed, *line))]
    Invalid {
        /// The field (key) that holds the value, e.g. `r1` or `base_joints[2]`.
        field: String,
        /// The value as written.
        value: String,
        /// What is allowed, e.g. `(0, 120)`.
        allowed: String,
        /// 1-based line in the input file, when known.
        line: Option<usize>,
    },
    /// The input could not be parsed (syntax, unknown key, wrong type).
    #[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
    Parse {
        /// What is wrong.
        message: String,
        /// 1-based line in the input file, when known.
        line: Option<usize>,
    },
    /// A design whose every value is in range but whose combination cannot
    /// be built (e.g. the home pose is out of reach). In a study this makes
    /// the design's row an error instead of stopping the run.
    #[error("infeasible design: {0}")]
    Infeasible(String),
    /// A computation cannot be carried out for this input (e.g. a canonical
    /// formulation for a non-planar platform).
    #[error("{0}")]
    Unsupported(String),
    /// An input file (design, study, trajectory, results) is missing,
    /// unreadable or not what it should be.
    #[error("{}: {reason}", path.display())]
    Input {
        /// The file or directory.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A study journal that cannot be trusted (a duplicated, foreign or
    /// garbled line before the last one).
    #[error("{}, line {line}: {reason}", path.display())]
    Journal {
        /// The journal file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong with the line.
        reason: String,
    },
    /// The output directory is held by another run.
    #[error("{} is in use by another run ({holder}); wait for it to finish or use another --out", dir.display())]
    Locked {
        /// The output directory.
        dir: PathBuf,
        /// Who holds the lock, as written in the lock file.
        holder: String,
    },
    /// Shard outputs that do not add up to the study.
    #[error("cannot merge: {0}")]
    Merge(String),
    /// Reading or writing a file failed (an internal failure: disk full,
    /// permissions, …).
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// What was being done (`write`, `create`, `read`, …).
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A table could not be built or written.
    #[error("table {}: {message}", path.display())]
    Table {
        /// The table file.
        path: PathBuf,
        /// What the table library said.
        message: String,
    },
    /// Forward kinematics rejected its input.
    #[error(transparent)]
    Fk(#[from] crate::fk::FkError),
    /// The all-modes solver rejected its input.
    #[error(transparent)]
    FkAll(#[from] crate::fk_all::FkAllError),
    /// A tracking run rejected its input.
    #[error(transparent)]
    Track(#[from] crate::track::TrackError),
    /// A picture or export file could not be made.
    #[error(transparent)]
    Plot(#[from] crate::output::plot::PlotError),
    /// The reference distance solver failed.
    #[error(transparent)]
    Distance(#[from] crate::constraints::distance::DistanceError),
    /// A failure that is nobody's input (a worker panicked, a poisoned lock).
    #[error("internal error: {0}")]
    Internal(String),
    /// The caller asked the run to stop ([`crate::Progress::cancelled`]);
    /// the units finished so far are in the journal, and a rerun resumes.
    #[error("interrupted: {0}")]
    Interrupted(String),
}

fn fmt_invalid(field: &str, value: &str, allowed: &str, line: Option<usize>) -> String {
    let at = line.map(|l| format!("line {l}: ")).unwrap_or_default();
    format!("{at}invalid value for `{field}`: {value} (allowed: {allowed})")
}

impl Error {
    /// An [`Error::Invalid`] without a line.
    pub fn invalid(
        field: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Error::Invalid {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
            line: None,
        }
    }

    /// An [`Error::Io`] for `path`.
    pub(crate) fn io(action: &'static str, path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            action,
            path: path.to_path_buf(),
            source,
        }
    }

    /// An [`Error::Input`] for `path`.
    pub fn input(path: &Path, reason: impl fmt::Display) -> Self {
        Error::Input {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        }
    }

    /// Attaches a line number when the error has none yet.
    pub(crate) fn at_line(self, l: Option<usize>) -> Self {
        match self {
            Error::Invalid {
                field,
                value,
                allowed,
                line: None,
            } => Error::Invalid {
                field,
                value,
                allowed,
                line: l,
            },
            Error::Parse {
                message,
                line: None,
            } => Error::Parse { message, line: l },
            e => e,
        }
    }

    /// The field named by an [`Error::Invalid`].
    pub(crate) fn field(&self) -> Option<&str> {
        match self {
            Error::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }

    /// The process exit status for this error: 2 when the input is at fault
    /// (the user can fix it), 1 for an internal failure. Decided by the
    /// variant alone; the match is exhaustive, so a new variant must choose.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Invalid { .. }
            | Error::Parse { .. }
            | Error::Infeasible(_)
            | Error::Unsupported(_)
            | Error::Input { .. }
            | Error::Journal { .. }
            | Error::Locked { .. }
            | Error::Merge(_)
            | Error::Fk(_)
            | Error::FkAll(_)
            | Error::Track(_) => 2,
            Error::Io { .. }
            | Error::Table { .. }
            | Error::Plot(_)
            | Error::Distance(_)
            | Error::Internal(_) => 1,
            // 128 + SIGINT, as a shell reports a run stopped by Ctrl-C.
            Error::Interrupted(_) => 130,
        }
    }
}

/// At most this many characters of a user's text (a CSV field, a column
/// name, a row of a data file) appear in a message; see [`quoted`].
pub const QUOTED_CHARS: usize = 40;

/// User text as a message shows it: whole when it has at most
/// [`QUOTED_CHARS`] characters, else its first [`QUOTED_CHARS`] characters,
/// an ellipsis and its length (`aaaa… (10000000 characters)`), so that a
/// huge field in a file gives a short message. Unquoted, for a name in
/// backticks; [`quoted`] adds quotes and escapes.
pub fn clipped(text: &str) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(QUOTED_CHARS) {
        None => std::borrow::Cow::Borrowed(text),
        Some((cut, _)) => std::borrow::Cow::Owned(format!(
            "{}… ({} characters)",
            &text[..cut],
            text.chars().count()
        )),
    }
}

/// User text in double quotes with Rust's escapes (as `{:?}` shows it),
/// cut as [`clipped`] cuts it: `"aaaa"… (10000000 characters)`. Every
/// message that quotes a value read from a file uses it.
pub fn quoted(text: &str) -> String {
    match text.char_indices().nth(QUOTED_CHARS) {
        None => format!("{text:?}"),
        Some((cut, _)) => format!("{:?}… ({} characters)", &text[..cut], text.chars().count()),
    }
}

/// A message from a library (the table reader, the YAML parser) that
/// may quote the user's text whole: kept when it has at most
/// 8 × [`QUOTED_CHARS`] characters, else its first and last
/// 4 × [`QUOTED_CHARS`] characters around an ellipsis and its length.
pub fn clipped_message(message: &str) -> std::borrow::Cow<'_, str> {
    let keep = 4 * QUOTED_CHARS;
    let n = message.chars().count();
    if n <= 2 * keep {
        return std::borrow::Cow::Borrowed(message);
    }
    let head: String = message.chars().take(keep).collect();
    let tail: String = message.chars().skip(n - keep).collect();
    std::borrow::Cow::Owned(format!("{head}… ({n} characters) …{tail}"))
}

/// What the schema's types accept, in the words of a file: a parser's
/// `expected u64` is `expected a whole number from 0 to 18446744073709551615`.
const TYPE_WORDS: [(&str, &str); 9] = [
    (
        "struct DesignSpec",
        "a design: a mapping of its keys (preset, model, r1, …)",
    ),
    (
        "struct StudyFileSchema",
        "a study: a mapping of schema, name, kind, design and its sections",
    ),
    (
        "struct EvalRow",
        "a row of the evaluations table (a mapping)",
    ),
    ("struct DesignRow", "a row of the designs table (a mapping)"),
    ("u64", "a whole number from 0 to 18446744073709551615"),
    ("usize", "a whole number from 0 to 18446744073709551615"),
    ("u32", "a whole number from 0 to 4294967295"),
    (
        "i64",
        "a whole number from -9223372036854775808 to 9223372036854775807",
    ),
    ("f64", "a number"),
];

/// A parser's message (YAML or JSON) with the Rust type names it may
/// show put in the words of the file: `expected u64` → `expected a whole
/// number from 0 to …`, `expected struct DesignSpec` → `expected a design:
/// …`, any other `expected struct X` → `expected a mapping`, and
/// `integer `N` as u128` (a number too large for any type) → `integer `N``.
pub fn in_plain_words(message: &str) -> String {
    let mut m = message.to_string();
    for wide in [" as u128", " as i128"] {
        if let Some(pos) = m.find(wide) {
            m.replace_range(pos..pos + wide.len(), "");
            m = m.replacen("invalid type: integer", "invalid value: integer", 1);
        }
    }
    let Some(pos) = m.rfind("expected ") else {
        return m;
    };
    let (head, tail) = m.split_at(pos + "expected ".len());
    let ends_at = |n: usize| {
        !tail[n..]
            .chars()
            .next()
            .is_some_and(|c| c.is_alphanumeric() || c == '_')
    };
    let known = TYPE_WORDS
        .iter()
        .find(|(t, _)| tail.starts_with(t) && ends_at(t.len()))
        .map(|(t, w)| (t.len(), *w));
    let other_struct = || {
        let name = tail.strip_prefix("struct ")?;
        let n = name
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(name.len());
        (n > 0).then_some(("struct ".len() + n, "a mapping"))
    };
    match known.or_else(other_struct) {
        Some((n, w)) => format!("{head}{w}{}", &tail[n..]),
        None => m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parser_type_names_are_put_in_the_words_of_a_file() {
        assert_eq!(
            in_plain_words("seed: invalid type: integer `1180591620717411303424` as u128, expected u64"),
            "seed: invalid value: integer `1180591620717411303424`, expected a whole number from 0 to 18446744073709551615"
        );
        assert_eq!(
            in_plain_words("invalid type: sequence, expected struct DesignSpec"),
            "invalid type: sequence, expected a design: a mapping of its keys (preset, model, r1, …)"
        );
        assert_eq!(
            in_plain_words("invalid type: string \"x\", expected struct EvalRow at line 1 column 3"),
            "invalid type: string \"x\", expected a row of the evaluations table (a mapping) at line 1 column 3"
        );
        assert_eq!(
            in_plain_words("invalid type: integer `3`, expected struct Foo"),
            "invalid type: integer `3`, expected a mapping"
        );
        assert_eq!(in_plain_words("expected `,` or `]`"), "expected `,` or `]`");
        assert_eq!(
            in_plain_words("missing field `name`"),
            "missing field `name`"
        );
    }

    #[test]
    fn exit_codes_follow_the_variant() {
        assert_eq!(Error::invalid("r1", 3, "(0, 1)").exit_code(), 2);
        assert_eq!(Error::input(Path::new("x.yaml"), "missing").exit_code(), 2);
        let io = std::io::Error::other("disk full");
        assert_eq!(
            Error::io("write", Path::new("t.parquet"), io).exit_code(),
            1
        );
        assert_eq!(Error::Internal("worker panicked".into()).exit_code(), 1);
    }

    #[test]
    fn io_errors_name_the_path_once() {
        let io = std::io::Error::from(std::io::ErrorKind::PermissionDenied);
        let e = Error::io("write", Path::new("out/designs.csv"), io).to_string();
        assert_eq!(e, "cannot write out/designs.csv: permission denied");
    }

    #[test]
    fn quoted_text_is_cut_to_a_few_dozen_characters() {
        assert_eq!(quoted("a,b"), "\"a,b\"");
        assert_eq!(clipped("x"), "x");
        let long = "é".repeat(10_000);
        let q = quoted(&long);
        // 40 two-byte characters, then the count of all of them.
        assert_eq!(q, format!("\"{}\"… (10000 characters)", "é".repeat(40)));
        assert_eq!(
            clipped(&long),
            format!("{}… (10000 characters)", "é".repeat(40))
        );
        let m = format!(
            "could not parse `{}` as f64 in column `z`",
            "7".repeat(1_000_000)
        );
        let c = clipped_message(&m);
        assert!(c.len() < 500, "{c}");
        assert!(c.starts_with("could not parse `777") && c.ends_with("777` as f64 in column `z`"));
        assert!(c.contains(&format!("({} characters)", m.len())));
        assert_eq!(clipped_message("short"), "short");
        let exact = "b".repeat(QUOTED_CHARS);
        assert_eq!(quoted(&exact), format!("{exact:?}"));
    }
}
