//! The documentation stays true:
//!
//! * every relative link of every Markdown file of the repository resolves to
//!   a file or folder of the repository, and every `#anchor` to a heading of
//!   the page it names (GitHub's heading slugs);
//! * every shell block marked `<!-- runs -->` (the line before its fence)
//!   runs: each `stewart …` command line of it, with the built binary, in a
//!   scratch copy of `studies/` and `examples/`, exits with status 0 (blocks
//!   of one page run in order, in one scratch folder, so a later block may
//!   read what an earlier one wrote);
//! * every flag that `stewart COMMAND --help` lists is in `docs/cli.md`;
//! * every path of the layout in `ARCHITECTURE.md` exists.
//!
//! Self-contained: only the standard library and the built binary.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Component, Path, PathBuf};
use std::process::{Command, Stdio};

/// The repository's root.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The marker of a block that the test runs (the line before its fence).
const RUNS: &str = "<!-- runs -->";

/// Every Markdown file of the repository, outside build output and hidden
/// folders, sorted.
fn markdown_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let path = e.path();
            if path.is_dir() {
                let skip = name.starts_with('.')
                    || matches!(
                        name.as_str(),
                        "target" | "node_modules" | "__pycache__" | "build" | "dist"
                    );
                if !skip {
                    walk(&path, out);
                }
            } else if name.ends_with(".md") {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(&root(), &mut out);
    out.sort();
    out
}

/// The path relative to the root, for messages.
fn rel(path: &Path) -> String {
    path.strip_prefix(root())
        .unwrap_or(path)
        .display()
        .to_string()
}

/// One line of a Markdown file, with whether it lies inside a fenced code
/// block (fences included).
struct Line<'a> {
    number: usize,
    text: &'a str,
    in_code: bool,
}

/// The lines of a Markdown text, each marked inside or outside fenced code.
fn lines(text: &str) -> Vec<Line<'_>> {
    let mut out = Vec::new();
    let mut fence: Option<(char, usize)> = None;
    for (i, text) in text.lines().enumerate() {
        let t = text.trim_start();
        let opener = ['`', '~']
            .into_iter()
            .find(|&c| t.starts_with(&c.to_string().repeat(3)));
        let in_code = match (fence, opener) {
            (None, Some(c)) => {
                fence = Some((c, t.chars().take_while(|&x| x == c).count()));
                true
            }
            (Some((c, n)), _) => {
                let run = t.chars().take_while(|&x| x == c).count();
                if run >= n && t[run * c.len_utf8()..].trim().is_empty() {
                    fence = None;
                }
                true
            }
            (None, None) => false,
        };
        out.push(Line {
            number: i + 1,
            text,
            in_code,
        });
    }
    out
}

/// Replaces inline code spans by a placeholder, so that nothing inside them
/// reads as a link.
fn without_code_spans(line: &str) -> String {
    let mut out = String::new();
    let mut rest = line;
    while let Some(start) = rest.find('`') {
        let ticks = rest[start..].chars().take_while(|&c| c == '`').count();
        let delim = "`".repeat(ticks);
        let after = &rest[start + ticks..];
        match after.find(&delim) {
            Some(end) => {
                out.push_str(&rest[..start]);
                out.push_str("code");
                rest = &after[end + ticks..];
            }
            None => break,
        }
    }
    out.push_str(rest);
    out
}

/// The targets of the inline links and images (`[text](target)`,
/// `![alt](target)`) and reference definitions (`[x]: target`) of a line.
fn link_targets(line: &str) -> Vec<String> {
    let line = without_code_spans(line);
    let mut out = Vec::new();
    let t = line.trim_start();
    if t.starts_with('[') {
        if let Some(end) = t.find("]:") {
            if let Some(target) = t[end + 2..].split_whitespace().next() {
                out.push(target.trim_matches(|c| c == '<' || c == '>').to_string());
            }
            return out;
        }
    }
    let mut rest = line.as_str();
    while let Some(at) = rest.find("](") {
        let after = &rest[at + 2..];
        let mut depth = 0usize;
        let mut end = None;
        for (i, c) in after.char_indices() {
            match c {
                '(' => depth += 1,
                ')' if depth == 0 => {
                    end = Some(i);
                    break;
                }
                ')' => depth -= 1,
                _ => {}
            }
        }
        let Some(end) = end else { break };
        let target = after[..end].split_whitespace().next().unwrap_or("");
        out.push(target.trim_matches(|c| c == '<' || c == '>').to_string());
        rest = &after[end..];
    }
    out
}

/// GitHub's anchor of a heading: the text lowercased, links reduced to their
/// text, every character but letters, digits, `-`, `_` and spaces dropped,
/// spaces turned into `-`.
fn slug(heading: &str) -> String {
    let mut text = String::new();
    let mut rest = heading;
    // `[text](url)` → `text`
    while let Some(open) = rest.find('[') {
        let Some(mid) = rest[open..].find("](") else {
            break;
        };
        let Some(close) = rest[open + mid..].find(')') else {
            break;
        };
        text.push_str(&rest[..open]);
        text.push_str(&rest[open + 1..open + mid]);
        rest = &rest[open + mid + close + 1..];
    }
    text.push_str(rest);
    text.trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            '-' | '_' => Some(c),
            c if c.is_alphanumeric() => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a Markdown text's headings (a repeated slug gets `-1`,
/// `-2`, … as on GitHub).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut out = BTreeSet::new();
    for l in lines(text) {
        if l.in_code {
            continue;
        }
        let t = l.text.trim_start();
        let hashes = t.chars().take_while(|&c| c == '#').count();
        if !(1..=6).contains(&hashes) || !t[hashes..].starts_with(' ') {
            continue;
        }
        let heading = t[hashes..].trim().trim_end_matches('#').trim();
        let s = slug(heading);
        let n = seen.entry(s.clone()).or_insert(0);
        out.insert(if *n == 0 {
            s.clone()
        } else {
            format!("{s}-{n}")
        });
        *n += 1;
    }
    out
}

/// `%xx` escapes decoded (anchors may be written either way).
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok();
            if let Some(b) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// `a/b/../c` → `a/c`, without touching the file system.
fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            c => out.push(c.as_os_str()),
        }
    }
    out
}

#[test]
fn every_relative_link_and_anchor_resolves() {
    let files = markdown_files();
    assert!(
        files.iter().any(|f| f.ends_with("README.md")),
        "no Markdown files found under {}",
        root().display()
    );
    let mut cache: BTreeMap<PathBuf, BTreeSet<String>> = BTreeMap::new();
    let mut anchors_of = |path: &Path| -> BTreeSet<String> {
        cache
            .entry(path.to_path_buf())
            .or_insert_with(|| anchors(&std::fs::read_to_string(path).unwrap_or_default()))
            .clone()
    };
    let mut broken = Vec::new();
    let mut checked = 0;
    for file in &files {
        let text = std::fs::read_to_string(file).expect("readable Markdown");
        for l in lines(&text) {
            if l.in_code {
                continue;
            }
            for target in link_targets(l.text) {
                if target.is_empty()
                    || target.contains("://")
                    || target.starts_with("mailto:")
                    || target.starts_with("data:")
                {
                    continue;
                }
                checked += 1;
                let (path, anchor) = match target.split_once('#') {
                    Some((p, a)) => (p, Some(percent_decode(a))),
                    None => (target.as_str(), None),
                };
                let path = percent_decode(path);
                let dest = if path.is_empty() {
                    file.clone()
                } else if let Some(abs) = path.strip_prefix('/') {
                    root().join(abs)
                } else {
                    normalise(&file.parent().expect("a folder").join(&path))
                };
                let at = format!("{}:{}: `{target}`", rel(file), l.number);
                if !dest.starts_with(root()) {
                    broken.push(format!("{at} leads outside the repository"));
                    continue;
                }
                if !dest.exists() {
                    broken.push(format!("{at}: no file {}", rel(&dest)));
                    continue;
                }
                if let Some(anchor) = anchor {
                    if dest.extension().is_none_or(|e| e != "md") {
                        broken.push(format!("{at}: an anchor into a file that is not Markdown"));
                    } else if !anchors_of(&dest).contains(&anchor) {
                        broken.push(format!(
                            "{at}: no heading `#{anchor}` in {} (its anchors: {:?})",
                            rel(&dest),
                            anchors_of(&dest)
                        ));
                    }
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
    assert!(
        checked > 50,
        "only {checked} links checked: is the parser right?"
    );
}

/// The words of a shell command line: quotes and backslashes as in `sh`; an
/// unquoted `#` starts a comment and an unquoted `|` ends the command (what
/// follows only filters its output).
fn shell_words(line: &str) -> Result<Vec<String>, String> {
    let mut words = Vec::new();
    let mut word = String::new();
    let mut in_word = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\'' => {
                in_word = true;
                loop {
                    match chars.next() {
                        Some('\'') => break,
                        Some(x) => word.push(x),
                        None => return Err("an unclosed ' quote".into()),
                    }
                }
            }
            '"' => {
                in_word = true;
                loop {
                    match chars.next() {
                        Some('"') => break,
                        Some('\\') => match chars.next() {
                            Some(x) => word.push(x),
                            None => return Err("a backslash at the end".into()),
                        },
                        Some(x) => word.push(x),
                        None => return Err("an unclosed \" quote".into()),
                    }
                }
            }
            '\\' => {
                in_word = true;
                if let Some(x) = chars.next() {
                    word.push(x);
                }
            }
            '#' if !in_word => break,
            '|' => break,
            '>' | '<' | ';' | '&' | '$' | '`' | '*' | '?' => {
                return Err(format!("`{c}` needs a shell; write the command without it"))
            }
            c if c.is_whitespace() => {
                if in_word {
                    words.push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            c => {
                in_word = true;
                word.push(c);
            }
        }
    }
    if in_word {
        words.push(word);
    }
    Ok(words)
}

/// A command of a marked block: where it is, its text, its words.
struct DocCommand {
    at: String,
    text: String,
    args: Vec<String>,
}

/// The commands of the marked blocks of a Markdown text, in order. A marked
/// block is a shell block and holds only `stewart` lines and comments.
fn marked_commands(file: &Path, text: &str) -> Vec<DocCommand> {
    let ls = lines(text);
    let mut out = Vec::new();
    for (i, l) in ls.iter().enumerate() {
        if l.in_code || l.text.trim() != RUNS {
            continue;
        }
        let at = |n: usize| format!("{}:{}", rel(file), n);
        let fence = ls.get(i + 1).expect("a block after the marker");
        let info = fence.text.trim_start().trim_start_matches('`').trim();
        assert!(
            fence.in_code && ["sh", "bash", "shell", "console"].contains(&info),
            "{}: `{RUNS}` must be followed by a shell block (```sh), not {:?}",
            at(l.number),
            fence.text
        );
        let mut logical = String::new();
        let mut start = 0;
        for body in ls[i + 2..].iter() {
            let t = body.text.trim();
            if t.starts_with("```") {
                break;
            }
            if logical.is_empty() {
                start = body.number;
                if t.is_empty() || t.starts_with('#') {
                    continue;
                }
            }
            if let Some(cont) = t.strip_suffix('\\') {
                logical.push_str(cont);
                logical.push(' ');
                continue;
            }
            logical.push_str(t);
            let words =
                shell_words(&logical).unwrap_or_else(|e| panic!("{}: {e}: {logical}", at(start)));
            assert!(
                words.first().map(String::as_str) == Some("stewart"),
                "{}: a block marked to run holds only `stewart` commands and comments, not: {logical}",
                at(start)
            );
            out.push(DocCommand {
                at: at(start),
                text: std::mem::take(&mut logical),
                args: words[1..].to_vec(),
            });
        }
    }
    out
}

/// Copies a folder tree.
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("create a scratch folder");
    for e in std::fs::read_dir(from).expect("readable folder").flatten() {
        let target = to.join(e.file_name());
        if e.path().is_dir() {
            copy_tree(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).expect("copy a file");
        }
    }
}

/// A fresh scratch folder holding copies of `studies/` and `examples/`.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stewart-docs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for sub in ["studies", "examples"] {
        copy_tree(&root().join(sub), &dir.join(sub));
    }
    dir
}

#[test]
fn every_command_of_a_block_marked_to_run_exits_0() {
    let mut ran = 0;
    let mut failures = Vec::new();
    for (k, file) in markdown_files().iter().enumerate() {
        let text = std::fs::read_to_string(file).expect("readable Markdown");
        let commands = marked_commands(file, &text);
        if commands.is_empty() {
            continue;
        }
        let dir = scratch(&k.to_string());
        for c in &commands {
            let t0 = std::time::Instant::now();
            let out = Command::new(env!("CARGO_BIN_EXE_stewart"))
                .args(&c.args)
                .current_dir(&dir)
                .stdin(Stdio::null())
                .env_remove("SLURM_ARRAY_TASK_ID")
                .env_remove("SLURM_ARRAY_TASK_MIN")
                .env_remove("SLURM_ARRAY_TASK_COUNT")
                .env_remove("JOB_COMPLETION_INDEX")
                .env_remove("STEWART_SHARD_COUNT")
                .output()
                .expect("the stewart binary starts");
            ran += 1;
            eprintln!("{:6.2} s  {}: {}", t0.elapsed().as_secs_f64(), c.at, c.text);
            if !out.status.success() {
                failures.push(format!(
                    "{}: `{}` exited with {}\nstdout:\n{}\nstderr:\n{}",
                    c.at,
                    c.text,
                    out.status,
                    String::from_utf8_lossy(&out.stdout),
                    String::from_utf8_lossy(&out.stderr)
                ));
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    assert!(
        ran >= 10,
        "only {ran} documented commands ran: are the blocks marked `{RUNS}`?"
    );
}

/// The long flags of a help text.
fn long_flags(help: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (i, _) in help.match_indices("--") {
        let before = help[..i].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '-') {
            continue;
        }
        let name: String = help[i + 2..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
            .collect();
        if !name.is_empty() && name != "help" && name != "version" {
            out.insert(name);
        }
    }
    out
}

#[test]
fn every_command_and_flag_of_the_help_is_in_the_cli_reference() {
    let doc = std::fs::read_to_string(root().join("docs/cli.md")).expect("docs/cli.md");
    let help = |args: &[&str]| -> String {
        let out = Command::new(env!("CARGO_BIN_EXE_stewart"))
            .args(args)
            .output()
            .expect("the stewart binary starts");
        assert!(out.status.success(), "stewart {args:?} failed");
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let top = help(&["--help"]);
    let commands: Vec<String> = top
        .split("Commands:")
        .nth(1)
        .expect("a command list in `stewart --help`")
        .lines()
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect();
    assert!(commands.len() >= 10, "commands: {commands:?}");
    let mut missing = Vec::new();
    for c in &commands {
        if !doc.contains(&format!("`stewart {c}")) {
            missing.push(format!("the command `stewart {c}`"));
        }
        for flag in long_flags(&help(&[c, "--help"])) {
            let documented = doc.match_indices(&format!("`--{flag}")).any(|(i, m)| {
                doc[i + m.len()..]
                    .chars()
                    .next()
                    .is_some_and(|n| !(n.is_ascii_alphanumeric() || n == '-'))
            });
            if !documented {
                missing.push(format!("`stewart {c} --{flag}`"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "not in docs/cli.md:\n{}",
        missing.join("\n")
    );
}

#[test]
fn every_path_of_the_architecture_layout_exists() {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let layout = text
        .split("\n## Layout\n")
        .nth(1)
        .expect("a `## Layout` section in ARCHITECTURE.md");
    let block = layout
        .split("```")
        .nth(1)
        .expect("the layout as a code block");
    let mut missing = Vec::new();
    let mut listed = 0;
    for line in block.lines().skip(1) {
        if line.starts_with(char::is_whitespace) || line.trim().is_empty() {
            continue;
        }
        let path = line.split_whitespace().next().unwrap_or_default();
        listed += 1;
        if !root().join(path).exists() {
            missing.push(path.to_string());
        }
    }
    assert!(listed > 20, "only {listed} paths in the layout");
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md lists paths that do not exist: {missing:?}"
    );
}

#[cfg(test)]
mod parser {
    use super::*;

    #[test]
    fn slugs_follow_github() {
        assert_eq!(
            slug("Certified volumes (`--certify`)"),
            "certified-volumes---certify"
        );
        assert_eq!(
            slug("Real-time tracking (§4, trajectories A and B at 500 Hz)"),
            "real-time-tracking-4-trajectories-a-and-b-at-500-hz"
        );
        assert_eq!(slug("Forward kinematics (§2–4)"), "forward-kinematics-24");
        assert_eq!(slug("The workspace (§6)"), "the-workspace-6");
        assert_eq!(slug("Model 2: d, θ, ψ, l_tool"), "model-2-d-θ-ψ-l_tool");
        assert_eq!(slug("See [the page](x.md) now"), "see-the-page-now");
    }

    #[test]
    fn repeated_headings_are_numbered() {
        let a = anchors("# A\n## Notes\n```\n# not a heading\n```\n## Notes\n");
        assert_eq!(
            a,
            ["a", "notes", "notes-1"]
                .map(String::from)
                .into_iter()
                .collect()
        );
    }

    #[test]
    fn links_outside_code_spans_are_found() {
        assert_eq!(
            link_targets("see [a](b.md#c) and ![p](d.png), not `[x](y)`"),
            ["b.md#c", "d.png"]
        );
        assert_eq!(link_targets("[ref]: ../x.md"), ["../x.md"]);
    }

    #[test]
    fn shell_words_quote_and_stop() {
        assert_eq!(
            shell_words(r#"stewart ik --pose "0,0,70,0,0,0" | head -2  # x"#).unwrap(),
            ["stewart", "ik", "--pose", "0,0,70,0,0,0"]
        );
        assert!(shell_words("stewart ik > out").is_err());
    }
}
