//! The resume journal of a study run: `journal.jsonl` in the output
//! directory, one JSON line per finished work unit, flushed to disk before
//! the unit is reported done.
//!
//! The first line is a header naming the study (SHA-256 of its text), its
//! kind, the shard and the number of units. Every later line is
//! `{"unit": ID, "rows": [...]}`. Opening a journal checks every line
//! against the study: the header must match, each unit id must be in range
//! and in this shard and appear once, and its rows must have the kind's row
//! schema. Only a torn *last* line (no final newline: the run was killed
//! while writing it) is dropped; anything else wrong is refused, naming the
//! line, because a journal that cannot be trusted must not become a table.
//!
//! Rows are stored through their YAML data model, where a float that is
//! NaN or infinite is an object `{"$f": "nan" | "inf" | "-inf"}`, so every
//! value survives the round trip bit for bit (JSON itself has no NaN).

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Seek, Write};
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value as Json;
use serde_yaml::Value as Yaml;

use super::runner::Shard;
use crate::error::{Error, Result};

/// The journal's file name in an output directory.
pub(crate) const JOURNAL_FILE: &str = "journal.jsonl";

/// The first line of a journal: which run it belongs to.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct JournalHeader {
    /// SHA-256 of the verbatim study file.
    pub study_sha256: String,
    /// Study kind (`workspace`, `fk_static`, `track`).
    pub kind: String,
    /// `K/N` or `all`.
    pub shard: String,
    /// Work units in the whole study.
    pub units: usize,
    /// SHA-256 of the input files the study names (a required workspace's
    /// points file, trajectory files); empty when it names none.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub inputs_sha256: String,
}

/// The finished units of a journal: unit id → its rows.
pub(crate) type Finished<R> = BTreeMap<usize, Vec<R>>;

/// An open journal, appending finished units.
pub(crate) struct Journal {
    file: File,
    path: PathBuf,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Line {
    unit: usize,
    rows: Json,
}

impl Journal {
    /// Opens (or creates) the journal in `dir` for the run described by
    /// `header`, returning the units already finished. `in_shard` says
    /// whether a unit id belongs to this run. A journal of another run is
    /// refused ([`Error::Input`]); a line that cannot be trusted is refused
    /// naming it ([`Error::Journal`]); a torn last line is cut off.
    pub(crate) fn open<R: DeserializeOwned>(
        dir: &Path,
        header: &JournalHeader,
        in_shard: &dyn Fn(usize) -> bool,
    ) -> Result<(Self, Finished<R>)> {
        let path = dir.join(JOURNAL_FILE);
        let (finished, valid_len) = if path.exists() {
            let (_, finished, valid_len) = read_lines(&path, Some(header), in_shard, false)?;
            (finished, valid_len)
        } else {
            (BTreeMap::new(), 0)
        };
        let io = |e| Error::io("write", &path, e);
        let mut file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(io)?;
        file.set_len(valid_len).map_err(io)?;
        file.seek(std::io::SeekFrom::End(0)).map_err(io)?;
        let mut journal = Self { file, path };
        if valid_len == 0 {
            let h = serde_json::to_string(header).map_err(|e| Error::Internal(e.to_string()))?;
            journal.write_line(&h)?;
        }
        Ok((journal, finished))
    }

    /// Appends one finished unit and flushes it to disk.
    pub(crate) fn append<R: Serialize>(&mut self, unit: usize, rows: &[R]) -> Result<()> {
        let line = encode_line(unit, rows)?;
        self.write_line(&line)
    }

    fn write_line(&mut self, line: &str) -> Result<()> {
        let mut buf = Vec::with_capacity(line.len() + 1);
        buf.extend_from_slice(line.as_bytes());
        buf.push(b'\n');
        let io = |e| Error::io("append to", &self.path, e);
        self.file.write_all(&buf).map_err(io)?;
        self.file.sync_data().map_err(io)
    }
}

/// Reads a finished journal (e.g. a shard's, for merging) with the same
/// checks as [`Journal::open`], against its own header.
pub(crate) fn read_journal<R: DeserializeOwned>(
    path: &Path,
) -> Result<(JournalHeader, Finished<R>)> {
    let (header, finished, _) = read_lines(path, None, &|_| true, false)?;
    let header = header.ok_or_else(|| Error::input(path, "the journal has no header line"))?;
    Ok((header, finished))
}

/// Reads a shard's journal of shares ([`crate::study::runner::Sharding::Shares`]:
/// a line per unit, any unit id) with the checks of [`read_journal`].
pub(crate) fn read_share_journal<R: DeserializeOwned>(
    path: &Path,
) -> Result<(JournalHeader, Finished<R>)> {
    let (header, finished, _) = read_lines(path, None, &|_| true, true)?;
    let header = header.ok_or_else(|| Error::input(path, "the journal has no header line"))?;
    Ok((header, finished))
}

/// Reads a journal written for the run `expected` (e.g. the merged batches
/// of an optimisation, read by each of its shards) with the same checks as
/// [`Journal::open`], without opening it for writing.
pub(crate) fn read_journal_of<R: DeserializeOwned>(
    path: &Path,
    expected: &JournalHeader,
) -> Result<Finished<R>> {
    let (_, finished, _) = read_lines(path, Some(expected), &|_| true, false)?;
    Ok(finished)
}

/// Reads and checks every line against `expect` (or, without it, against
/// the file's own header). Returns the header (if the file had one), the
/// finished units and the byte length of the trusted prefix.
fn read_lines<R: DeserializeOwned>(
    path: &Path,
    expect: Option<&JournalHeader>,
    in_shard: &dyn Fn(usize) -> bool,
    shares: bool,
) -> Result<(Option<JournalHeader>, Finished<R>, u64)> {
    let file = File::open(path).map_err(|e| Error::io("read", path, e))?;
    let mut reader = BufReader::new(file);
    let mut header: Option<JournalHeader> = None;
    let mut shard: Option<Option<Shard>> = None;
    let mut finished = BTreeMap::new();
    let mut valid_len = 0u64;
    let mut buf = Vec::new();
    let plain = |e: &dyn std::fmt::Display| crate::error::in_plain_words(&e.to_string());
    let bad = |line: usize, reason: String| Error::Journal {
        path: path.to_path_buf(),
        line,
        reason,
    };
    for n in 1.. {
        buf.clear();
        let len = reader
            .read_until(b'\n', &mut buf)
            .map_err(|e| Error::io("read", path, e))?;
        if len == 0 || buf.last() != Some(&b'\n') {
            break; // the end, or a torn last line: cut off, its unit runs again
        }
        let text =
            std::str::from_utf8(&buf[..len - 1]).map_err(|_| bad(n, "not UTF-8 text".into()))?;
        if let Some(h) = &header {
            let line: Line = serde_json::from_str(text)
                .map_err(|e| bad(n, format!("not a journal entry ({})", plain(&e))))?;
            if line.unit >= h.units {
                return Err(bad(
                    n,
                    format!(
                        "unit {} is not in the study (units 0 to {})",
                        line.unit,
                        h.units.saturating_sub(1)
                    ),
                ));
            }
            let ours = match &shard {
                Some(s) => s.is_none_or(|s| s.contains(line.unit)),
                None => in_shard(line.unit),
            };
            if !ours {
                return Err(bad(
                    n,
                    format!("unit {} is not in this shard ({})", line.unit, h.shard),
                ));
            }
            let rows: Vec<R> = decode_rows(line.rows)
                .map_err(|e| bad(n, format!("rows of unit {}: {}", line.unit, plain(&e))))?;
            if finished.insert(line.unit, rows).is_some() {
                return Err(bad(n, format!("unit {} appears twice", line.unit)));
            }
        } else {
            let h: JournalHeader = serde_json::from_str(text)
                .map_err(|e| bad(n, format!("not a journal header ({})", plain(&e))))?;
            match expect {
                Some(e) if e != &h => {
                    let dir = path.parent().unwrap_or(path);
                    let same_study = JournalHeader {
                        inputs_sha256: e.inputs_sha256.clone(),
                        ..h.clone()
                    } == *e;
                    if same_study {
                        return Err(Error::input(
                            dir,
                            "holds a run of this study on other input files (a points or trajectory file changed since); use another --out or remove the directory",
                        ));
                    }
                    return Err(Error::input(dir, another_run(dir, &h, e)));
                }
                Some(_) => {}
                None => {
                    let label = Shard::parse_label(&h.shard).map_err(|r| bad(n, r))?;
                    // A share of each unit holds any unit id.
                    shard = Some(label.filter(|_| !shares));
                }
            }
            header = Some(h);
        }
        valid_len += len as u64;
    }
    Ok((header, finished, valid_len))
}

/// Why the journal of `dir`, whose header is `found`, is not of the run
/// `expected`: what differs, with both values (a different study file by
/// the studies' names, from `run.json` when it is there, and the first
/// digits of both SHA-256; a different kind, shard or number of units).
fn another_run(dir: &Path, found: &JournalHeader, expected: &JournalHeader) -> String {
    let short = |h: &str| format!("{}…", &h[..12.min(h.len())]);
    let mut diffs = Vec::new();
    if found.study_sha256 != expected.study_sha256 {
        let name = super::run_meta::RunMeta::read(dir)
            .map(|m| format!("study \"{}\", ", m.study_name))
            .unwrap_or_default();
        diffs.push(format!(
            "of a different study file ({name}sha256 {}; the study file run now has sha256 {})",
            short(&found.study_sha256),
            short(&expected.study_sha256)
        ));
    }
    if found.kind != expected.kind {
        diffs.push(format!(
            "of kind {} (this study is kind {})",
            found.kind, expected.kind
        ));
    }
    if found.shard != expected.shard {
        diffs.push(format!(
            "of shard {} (this run is shard {})",
            found.shard, expected.shard
        ));
    }
    if found.units != expected.units && found.study_sha256 == expected.study_sha256 {
        diffs.push(format!(
            "of {} work units (this run has {})",
            found.units, expected.units
        ));
    }
    if diffs.is_empty() {
        diffs.push("of another run".into());
    }
    format!(
        "holds a run {}; use another --out or remove the directory",
        diffs.join(", ")
    )
}

fn encode_line<R: Serialize>(unit: usize, rows: &[R]) -> Result<String> {
    let yaml = serde_yaml::to_value(rows).map_err(|e| Error::Internal(e.to_string()))?;
    let line = Line {
        unit,
        rows: yaml_to_json(yaml),
    };
    serde_json::to_string(&line).map_err(|e| Error::Internal(e.to_string()))
}

fn decode_rows<R: DeserializeOwned>(rows: Json) -> std::result::Result<Vec<R>, String> {
    let yaml = json_to_yaml(rows)?;
    serde_yaml::from_value(yaml).map_err(|e| e.to_string())
}

fn yaml_to_json(v: Yaml) -> Json {
    match v {
        Yaml::Null => Json::Null,
        Yaml::Bool(b) => Json::Bool(b),
        Yaml::Number(n) => {
            if let Some(u) = n.as_u64() {
                Json::from(u)
            } else if let Some(i) = n.as_i64() {
                Json::from(i)
            } else {
                let x = n.as_f64().unwrap_or(f64::NAN);
                match serde_json::Number::from_f64(x) {
                    Some(num) => Json::Number(num),
                    None => {
                        let s = if x.is_nan() {
                            "nan"
                        } else if x > 0.0 {
                            "inf"
                        } else {
                            "-inf"
                        };
                        serde_json::json!({ "$f": s })
                    }
                }
            }
        }
        Yaml::String(s) => Json::String(s),
        Yaml::Sequence(s) => Json::Array(s.into_iter().map(yaml_to_json).collect()),
        Yaml::Mapping(m) => Json::Object(
            m.into_iter()
                .map(|(k, v)| {
                    let key = match k {
                        Yaml::String(s) => s,
                        other => serde_yaml::to_string(&other)
                            .unwrap_or_default()
                            .trim()
                            .to_string(),
                    };
                    (key, yaml_to_json(v))
                })
                .collect(),
        ),
        Yaml::Tagged(t) => serde_json::json!({
            "$tag": t.tag.to_string(),
            "value": yaml_to_json(t.value),
        }),
    }
}

fn json_to_yaml(v: Json) -> std::result::Result<Yaml, String> {
    Ok(match v {
        Json::Null => Yaml::Null,
        Json::Bool(b) => Yaml::Bool(b),
        Json::Number(n) => {
            if let Some(u) = n.as_u64() {
                Yaml::from(u)
            } else if let Some(i) = n.as_i64() {
                Yaml::from(i)
            } else {
                Yaml::from(n.as_f64().ok_or("a number out of range")?)
            }
        }
        Json::String(s) => Yaml::String(s),
        Json::Array(a) => {
            Yaml::Sequence(a.into_iter().map(json_to_yaml).collect::<Result<_, _>>()?)
        }
        Json::Object(mut o) => {
            if o.len() == 1 {
                if let Some(Json::String(s)) = o.get("$f") {
                    let x = match s.as_str() {
                        "nan" => f64::NAN,
                        "inf" => f64::INFINITY,
                        "-inf" => f64::NEG_INFINITY,
                        other => return Err(format!("unknown float {other:?}")),
                    };
                    return Ok(Yaml::from(x));
                }
            }
            if o.len() == 2 && o.contains_key("$tag") {
                if let (Some(Json::String(tag)), Some(value)) =
                    (o.remove("$tag"), o.remove("value"))
                {
                    return Ok(Yaml::Tagged(Box::new(serde_yaml::value::TaggedValue {
                        tag: serde_yaml::value::Tag::new(tag),
                        value: json_to_yaml(value)?,
                    })));
                }
                return Err("a malformed tagged value".into());
            }
            Yaml::Mapping(
                o.into_iter()
                    .map(|(k, v)| Ok((Yaml::String(k), json_to_yaml(v)?)))
                    .collect::<std::result::Result<_, String>>()?,
            )
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Row {
        id: usize,
        x: f64,
        v: Vec<f64>,
        o: Option<f64>,
        name: String,
    }

    fn header() -> JournalHeader {
        JournalHeader {
            study_sha256: "ab".repeat(32),
            kind: "workspace".into(),
            shard: "all".into(),
            units: 4,
            inputs_sha256: String::new(),
        }
    }

    fn tmp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("stewart-journal-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn rows_round_trip_bit_for_bit_including_non_finite_floats() {
        let rows = vec![Row {
            id: 3,
            x: 0.1 + 0.2,
            v: vec![
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                -0.0,
                1e-300,
                5.0,
            ],
            o: None,
            name: "$f".into(),
        }];
        let line = encode_line(3, &rows).unwrap();
        let parsed: Line = serde_json::from_str(&line).unwrap();
        let back: Vec<Row> = decode_rows(parsed.rows).unwrap();
        assert_eq!(back[0].x.to_bits(), rows[0].x.to_bits());
        for (a, b) in back[0].v.iter().zip(&rows[0].v) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert_eq!(back[0].name, "$f");
    }

    #[test]
    fn resume_keeps_units_and_cuts_a_torn_last_line() {
        let dir = tmp("torn");
        let all = |_: usize| true;
        let (mut j, done) = Journal::open::<Row>(&dir, &header(), &all).unwrap();
        assert!(done.is_empty());
        let row = |id| Row {
            id,
            x: 1.0,
            v: vec![],
            o: Some(2.0),
            name: "a".into(),
        };
        j.append(0, &[row(0)]).unwrap();
        j.append(2, &[row(2)]).unwrap();
        drop(j);
        let path = dir.join(JOURNAL_FILE);
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(b"{\"unit\": 1, \"ro").unwrap();
        drop(f);
        let (_, done) = Journal::open::<Row>(&dir, &header(), &all).unwrap();
        assert_eq!(done.keys().copied().collect::<Vec<_>>(), vec![0, 2]);
        assert!(std::fs::read_to_string(&path).unwrap().ends_with('\n'));
    }

    #[test]
    fn untrustworthy_lines_are_refused_naming_the_line() {
        let dir = tmp("bad");
        let all = |_: usize| true;
        let (mut j, _) = Journal::open::<Row>(&dir, &header(), &all).unwrap();
        let r = Row {
            id: 0,
            x: 1.0,
            v: vec![],
            o: None,
            name: "a".into(),
        };
        j.append(0, std::slice::from_ref(&r)).unwrap();
        drop(j);
        let path = dir.join(JOURNAL_FILE);
        let good = std::fs::read_to_string(&path).unwrap();
        let entry = good.lines().nth(1).unwrap().to_string();
        let cases = [
            (format!("{good}{entry}\n"), 3, "twice"),
            (
                format!(
                    "{good}{}\n",
                    entry.replacen("\"unit\":0", "\"unit\":9999", 1)
                ),
                3,
                "not in the study",
            ),
            (
                format!("{good}garbage\n{entry}\n"),
                3,
                "not a journal entry",
            ),
            (
                format!("{good}{}\n", entry.replace("\"x\":1.0", "\"x\":\"one\"")),
                3,
                "rows of unit",
            ),
        ];
        for (text, line, what) in cases {
            std::fs::write(&path, &text).unwrap();
            let e = Journal::open::<Row>(&dir, &header(), &all).err().unwrap();
            assert_eq!(e.exit_code(), 2);
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("line {line}")) && msg.contains(what),
                "{msg}"
            );
        }
        // Not in this shard.
        std::fs::write(&path, &good).unwrap();
        let e = Journal::open::<Row>(&dir, &header(), &|u| u % 2 == 1)
            .err()
            .unwrap();
        assert!(e.to_string().contains("not in this shard"), "{e}");
        // Another study.
        let mut other = header();
        other.study_sha256 = "cd".repeat(32);
        let e = Journal::open::<Row>(&dir, &other, &all).err().unwrap();
        assert!(
            e.to_string().contains(&format!(
                "holds a run of a different study file (sha256 {}…; the study file run now has sha256 {}…)",
                "ab".repeat(6),
                "cd".repeat(6)
            )),
            "{e}"
        );
    }
}
