//! Bounds on design and study files before their YAML is parsed: a size
//! limit checked while reading ([`read_source_file`]: a device or a FIFO
//! that never ends is refused once the limit is passed, not read until
//! memory runs out) and a nesting limit on flow collections
//! ([`check_nesting`]: the YAML parser takes time quadratic in the depth of
//! nested `[`/`{`). Both limits are documented in docs/design-files.md.
//! Large data (poses, lengths, points, trajectories) goes in data files,
//! which have their own readers.

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// The largest design or study file read: 16 MiB (the shipped ones are a
/// few kB).
pub const MAX_SOURCE_BYTES: u64 = 16 << 20;

/// The deepest nesting of flow collections (`[…]`, `{…}`) in a design or
/// study file: 64 (a design file needs 2, `[[x, y, z], …]`).
pub const MAX_FLOW_DEPTH: usize = 64;

/// The text of a design or study file (`what`: `design` or `study`),
/// refused (exit 2, naming the file and the limit) when it is longer than
/// [`MAX_SOURCE_BYTES`] — found by reading at most one byte more, so an
/// endless input stops there — or is not UTF-8.
pub(crate) fn read_source_file(path: &Path, what: &str) -> Result<String> {
    let cannot = |e: std::io::Error| Error::Parse {
        message: format!("cannot read {what} file {}: {e}", path.display()),
        line: None,
    };
    let file = std::fs::File::open(path).map_err(cannot)?;
    let mut bytes = Vec::new();
    file.take(MAX_SOURCE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > MAX_SOURCE_BYTES {
        return Err(Error::input(
            path,
            format!(
                "the {what} file is larger than {} MiB (allowed: at most {} bytes; large data goes in data files, see docs/data-files.md)",
                MAX_SOURCE_BYTES >> 20,
                MAX_SOURCE_BYTES
            ),
        ));
    }
    String::from_utf8(bytes).map_err(|_| {
        cannot(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        ))
    })
}

/// Refuses YAML text whose flow collections nest deeper than
/// [`MAX_FLOW_DEPTH`], naming the line where the limit is passed; a linear
/// scan run before the parser. A `[` or `{` opens a collection where a
/// YAML node can start (at the start of a line or after whitespace or
/// `[{,`, the last other character on the line before it being none or one
/// of `:-?[{,`), outside quoted strings and comments; in a plain scalar
/// such as `name: a[1]` it is text.
pub(crate) fn check_nesting(src: &str) -> Result<()> {
    let mut depth = 0usize;
    // The quote that opened the string the scan is in (multi-line strings
    // go on to the next line).
    let mut quote: Option<u8> = None;
    for (n, line) in src.lines().enumerate() {
        let b = line.as_bytes();
        // The last character that is not whitespace, outside strings.
        let mut last: Option<u8> = None;
        let mut i = 0;
        while i < b.len() {
            let c = b[i];
            if let Some(q) = quote {
                if q == b'"' && c == b'\\' {
                    i += 2;
                    continue;
                }
                if c == q {
                    if q == b'\'' && b.get(i + 1) == Some(&b'\'') {
                        i += 2;
                        continue;
                    }
                    quote = None;
                    last = Some(c);
                }
                i += 1;
                continue;
            }
            let after_space = i == 0 || matches!(b[i - 1], b' ' | b'\t' | b'[' | b'{' | b',');
            let node_start =
                after_space && matches!(last, None | Some(b':' | b'-' | b'?' | b'[' | b'{' | b','));
            // What `last` becomes: in a plain scalar outside any flow
            // collection (`name: a,[1]`), `,`, `[` and `{` are text.
            let mut seen = c;
            match c {
                b'#' if i == 0 || matches!(b[i - 1], b' ' | b'\t') => break,
                b'"' | b'\'' if node_start || depth > 0 && after_space => quote = Some(c),
                b'[' | b'{' | b',' if depth == 0 && !node_start => seen = b'a',
                b'[' | b'{' => {
                    depth += 1;
                    if depth > MAX_FLOW_DEPTH {
                        return Err(Error::Parse {
                            message: format!(
                                "lists or mappings nested more than {MAX_FLOW_DEPTH} deep (allowed: at most {MAX_FLOW_DEPTH} levels of [ ] and {{ }})"
                            ),
                            line: Some(n + 1),
                        });
                    }
                }
                b']' | b'}' if depth > 0 => depth -= 1,
                _ => {}
            }
            if !matches!(c, b' ' | b'\t') {
                last = Some(seen);
            }
            i += 1;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn depth_error(src: &str) -> Option<usize> {
        match check_nesting(src) {
            Ok(()) => None,
            Err(Error::Parse { line, .. }) => line,
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn nesting_is_counted_outside_strings_comments_and_plain_text() {
        let deep = |n: usize| format!("{}{}", "[".repeat(n), "]".repeat(n));
        assert_eq!(depth_error(&format!("a: {}\n", deep(MAX_FLOW_DEPTH))), None);
        assert_eq!(
            depth_error(&format!("name: x\na: {}\n", deep(MAX_FLOW_DEPTH + 1))),
            Some(2)
        );
        // Across lines, with mappings.
        let multi = format!("a:\n{}\n{}\n", "{b: ".repeat(70), "}".repeat(70));
        assert_eq!(depth_error(&multi), Some(2));
        // Brackets in strings, comments and plain scalars are text.
        let many = "[".repeat(200);
        for text in [
            format!("name: \"{many}\"\n"),
            format!("name: '{many}'\n"),
            format!("name: 'it''s {many}'\n"),
            format!("name: \"a \\\" {many}\"\n"),
            format!("r1: 50 # {many}\n"),
            format!("name: it's{many}\n"),
            format!("name: a{many}\n"),
            format!("name: a,{many}\n"),
            format!("name: a [{many}\n"),
            format!("notes: |\n  text {many}\n"),
            format!("a: [\"{many}\", '{many}']\n"),
            format!("name: \"two\n  lines {many}\"\n"),
        ] {
            assert_eq!(depth_error(&text), None, "{text}");
        }
    }
}
