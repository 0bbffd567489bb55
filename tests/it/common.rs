//! Helpers and fixtures shared by the areas (`use crate::common::{...}`).
//!
//! The folder helpers ([`scratch`], [`tmpdir`], [`write`],
//! [`validate_error`]) find the calling area from where they are called
//! (`#[track_caller]`), so that every area has its own scratch folder and
//! the areas' tests never share a folder. A helper added here that calls
//! one of them must be `#[track_caller]` too.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use assert_cmd::Command;
use polars::prelude::{DataFrame, ParquetReader, SerReader};
use stewart::geometry::{Design, GuidewayDesign, StewartDesign};

/// The `stewart` binary of this build, ready for arguments.
pub fn stewart() -> Command {
    Command::cargo_bin("stewart").expect("binary built")
}

/// Runs `cmd` and checks that it succeeds, showing its standard error if
/// not.
pub fn succeeds(cmd: &mut Command) -> std::process::Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs `cmd`, checks that it succeeds (showing its standard error if
/// not) and parses its standard output as JSON.
pub fn json_output(cmd: &mut Command) -> serde_json::Value {
    serde_json::from_slice(&succeeds(cmd).stdout).unwrap()
}

/// The calling area's scratch folder: `<CARGO_TARGET_TMPDIR>/<area>`, the
/// area being the file the call is written in (e.g. `target/tmp/pictures`
/// for `pictures.rs`), kept after the run for inspection.
#[track_caller]
pub fn scratch() -> PathBuf {
    let caller = std::panic::Location::caller().file();
    let area = Path::new(caller)
        .file_stem()
        .and_then(|s| s.to_str())
        .expect("a source file name");
    assert!(
        area != "common",
        "{caller}: a helper in common.rs that calls scratch() must be #[track_caller]"
    );
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(area)
}

/// A fresh, empty folder for one test: `tag` in [`scratch`], emptied if it
/// exists (so `tag` must be unique among the area's tests).
#[track_caller]
pub fn tmpdir(tag: &str) -> PathBuf {
    let d = scratch().join(tag);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create the test folder");
    d
}

/// Writes `text` to the file `name` in the `files` folder of [`scratch`]
/// (shared by the area's tests, so `name` must be unique) and returns
/// its path.
#[track_caller]
pub fn write(name: &str, text: &str) -> PathBuf {
    let dir = scratch().join("files");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The paper's Table 1 design (6-6 Stewart platform).
pub fn table1() -> Design {
    Design::Stewart(StewartDesign::table1())
}

/// The paper's Table 2 design (fixed struts on guideways).
pub fn table2() -> Design {
    Design::Guideway(GuidewayDesign::table2())
}

/// A small but real sweep (coarse grid so the test is quick).
pub const SWEEP: &str = "schema: 1
name: small
kind: workspace
design:
  preset: table1
sweep:
  product:
    r2: [20, 25, 30]
    phi_deg: [20, 40]
workspace:
  grid_step: 4.0
  theta_max_deg: 10
  theta_step_deg: 5
  azimuths: 6
  strut_diameter: 2
";

/// Writes `text` as `study.yaml` in `dir` and returns its path.
pub fn write_study(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("study.yaml");
    std::fs::write(&p, text).unwrap();
    p
}

/// `stewart validate` on a broken study: checks the exit status 2 and
/// returns the message without the study's path in front. Each call has
/// its own folder (`err-<n>` in [`scratch`]), so that tests running at
/// the same time never see each other's study.
#[track_caller]
pub fn validate_error(text: &str) -> String {
    static CALLS: AtomicUsize = AtomicUsize::new(0);
    let d = tmpdir(&format!("err-{}", CALLS.fetch_add(1, Ordering::Relaxed)));
    let s = write_study(&d, text);
    let out = stewart().arg("validate").arg(&s).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let e = String::from_utf8(out.stderr).unwrap();
    e.split_once("study.yaml: ")
        .map(|x| x.1.to_string())
        .unwrap_or(e)
        .trim()
        .to_string()
}

/// `stewart run STUDY --out OUT EXTRA...`, its output whatever the status.
pub fn run_cli(study: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    stewart()
        .arg("run")
        .arg(study)
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .expect("the binary runs")
}

/// The Parquet file `path`, read whole.
pub fn read_parquet(path: &Path) -> DataFrame {
    let f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    ParquetReader::new(f)
        .finish()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A decoded 8-bit RGB PNG.
pub struct Png {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Png {
    /// The colour of pixel (x, y).
    pub fn at(&self, x: i32, y: i32) -> (u8, u8, u8) {
        let i = (y as usize * self.width as usize + x as usize) * 3;
        (self.rgb[i], self.rgb[i + 1], self.rgb[i + 2])
    }
}

/// Reads an 8-bit RGB PNG (as the pictures are written).
pub fn read_png(path: &Path) -> Png {
    let f = std::fs::File::open(path).expect("open the PNG");
    let mut reader = png::Decoder::new(std::io::BufReader::new(f))
        .read_info()
        .expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("a buffer size")];
    let info = reader.next_frame(&mut buf).expect("PNG image data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    Png {
        width: info.width,
        height: info.height,
        rgb: buf,
    }
}

/// Whether `p` lies in the convex polygon `poly` (vertices in cyclic
/// order, either orientation): `Some(true)` inside by more than `tol`,
/// `Some(false)` outside by more than `tol` (always, for fewer than three
/// vertices), `None` within `tol` of its boundary.
pub fn in_convex_polygon(poly: &[[f64; 2]], p: [f64; 2], tol: f64) -> Option<bool> {
    let n = poly.len();
    if n < 3 {
        return Some(false);
    }
    let signed: f64 = (0..n)
        .map(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    let orient = signed.signum();
    let mut near = false;
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let len = ex.hypot(ey);
        if len == 0.0 {
            continue;
        }
        // Signed distance of p to the edge's line, positive inside.
        let d = orient * (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / len;
        if d < -tol {
            return Some(false);
        }
        near |= d <= tol;
    }
    if near {
        None
    } else {
        Some(true)
    }
}
