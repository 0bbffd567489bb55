//! The pictures and export files parse back and show what they were given.

use std::collections::HashMap;
use std::fs;
use std::path::Path;

use crate::common::{read_png, tmpdir};
use stewart::output::plot::{
    failure_colour, level_shade, write_error_plot, write_failure_section, write_line_plot,
    write_section, write_sweep_plot, ImageFormat, PlotError, SectionStyle, REACHABLE_COLOUR,
};
use stewart::output::vtk::{
    grid_points, write_ply_points, write_vtk_hexapod, write_vtk_structured_points, HexapodLines,
};
use stewart::workspace::{Grid, Section, SectionBuilder, SectionError};

const RINGS: [f64; 5] = [0.0, 5.0, 10.0, 15.0, 20.0];

/// A synthetic design grid shaped like a Fig. 10 workspace: nested lenses,
/// level k where (x² + y²)/a_k² + (z − z0)²/b_k² ≤ 1 with a_k, b_k shrinking
/// in k, tilted a little in y so no plane is symmetric. First failures:
/// below the lens centre base collision, near the rim strut length, above
/// it joint cone, and a strut-collision band.
struct Design {
    grid: Grid,
    levels: Vec<i8>,
    failures: Vec<u8>,
}

fn lens(step: f64, half: i64, zr: (i64, i64)) -> Design {
    let grid = Grid {
        step,
        ix: (-half * 2 / 3, half * 2 / 3),
        iy: (-half, half),
        iz: zr,
    };
    let z0 = (zr.0 + zr.1) as f64 / 2.0 * step;
    let a0 = half as f64 * step * 0.85;
    let b0 = (zr.1 - zr.0) as f64 * step * 0.42;
    let (nx, ny, nz) = grid.dims();
    let mut levels = Vec::with_capacity(nx * ny * nz);
    let mut failures = Vec::with_capacity(nx * ny * nz);
    for i in grid.ix.0..=grid.ix.1 {
        for j in grid.iy.0..=grid.iy.1 {
            for k in grid.iz.0..=grid.iz.1 {
                let (x, y, z) = (i as f64 * step, j as f64 * step, k as f64 * step);
                let mut level = -1i8;
                for kk in 0..RINGS.len() {
                    let s = 1.0 - 0.16 * kk as f64;
                    let (a, b) = (a0 * s, b0 * s);
                    let zc = z0 + 0.08 * y + 0.1 * b0 * kk as f64;
                    if (x * x + y * y) / (a * a) + (z - zc).powi(2) / (b * b) <= 1.0 {
                        level = kk as i8;
                    }
                }
                let code = if level == RINGS.len() as i8 - 1 {
                    0
                } else if z < z0 - 0.5 * b0 {
                    5
                } else if y.abs() > 0.7 * a0 {
                    1
                } else if (y - 0.3 * a0).abs() < 0.08 * a0 {
                    4
                } else {
                    3
                };
                levels.push(level);
                failures.push(code);
            }
        }
    }
    Design {
        grid,
        levels,
        failures,
    }
}

/// Counts of each level (index level + 1, so −1 is index 0).
fn level_histogram(levels: &[i8], n: usize) -> Vec<usize> {
    let mut h = vec![0; n + 1];
    for &l in levels {
        h[(l + 1) as usize] += 1;
    }
    h
}

fn hex(c: (u8, u8, u8)) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

fn no_temp_files(dir: &Path) {
    for e in fs::read_dir(dir).expect("list the folder") {
        let name = e.expect("an entry").file_name();
        let name = name.to_string_lossy();
        assert!(!name.ends_with(".tmp"), "temporary file {name} left behind");
    }
}

#[test]
fn section_png_draws_every_cell_once_with_its_shade() {
    let dir = tmpdir("section_png");
    let d = lens(1.0, 30, (40, 100));
    let sec = Section::from_grid(&d.grid, &d.levels, &d.failures, 'x', 0.0)
        .expect("x = 0 is in the grid");
    assert_eq!((sec.u_label.as_str(), sec.v_label.as_str()), ("y", "z"));
    let mut style = SectionStyle::new("lens design", &RINGS, 12345.0);
    style.unit = Some("mm");
    style.size = (1100, 760);
    let path = dir.join("section.png");
    let counts = write_section(&path, ImageFormat::Png, &sec, &style).expect("write the section");

    // Golden check: the shades drawn are the levels of the section.
    let hist = level_histogram(&sec.levels, RINGS.len());
    assert_eq!(counts.unreachable, hist[0]);
    assert_eq!(counts.per_level, hist[1..].to_vec());
    assert_eq!(
        counts.unreachable + counts.per_level.iter().sum::<usize>(),
        sec.u.len() * sec.v.len()
    );
    assert!(
        counts.per_level.iter().all(|&c| c > 0),
        "every level shows: {counts:?}"
    );

    // The picture has the requested size and each cell centre the right colour.
    let img = read_png(&path);
    assert_eq!((img.width, img.height), style.size);
    let (nu, nv) = sec.dims();
    for iu in 0..nu {
        for iv in 0..nv {
            let lev = sec.levels[iu * nv + iv];
            let (x, y) = counts.frame.to_pixel(sec.u[iu], sec.v[iv]);
            let want = level_shade(lev, RINGS.len()).unwrap_or((255, 255, 255));
            assert_eq!(
                img.at(x, y),
                want,
                "cell ({iu}, {iv}) level {lev} at pixel ({x}, {y})"
            );
        }
    }
    // Cells are square on screen.
    let (x0, y0) = counts.frame.to_pixel(0.0, 50.0);
    let (x1, y1) = counts.frame.to_pixel(10.0, 60.0);
    assert!(((x1 - x0) - (y0 - y1)).abs() <= 1, "{x0} {x1} {y0} {y1}");
    no_temp_files(&dir);
}

#[test]
fn section_svg_has_title_and_one_rect_per_cell() {
    let dir = tmpdir("section_svg");
    let d = lens(2.0, 12, (10, 40));
    let sec = Section::from_grid(&d.grid, &d.levels, &d.failures, 'x', 0.4).expect("x = 0 plane");
    assert_eq!(sec.value, 0.0);
    let style = SectionStyle::new("Table 1 design", &RINGS, 30099.0);
    let path = dir.join("section.svg");
    let counts = write_section(&path, ImageFormat::Svg, &sec, &style).expect("write the section");
    let text = fs::read_to_string(&path).expect("read the SVG");
    assert!(text.starts_with("<svg"), "{}", &text[..40.min(text.len())]);
    assert!(text.contains("Table 1 design"));
    assert!(text.contains("V(ϑmax = 20°) = 30099"));
    assert!(text.contains("ϑmax = 20°"));
    let hist = level_histogram(&sec.levels, RINGS.len());
    for k in 0..RINGS.len() {
        let fill = format!(
            "fill=\"{}\"",
            hex(level_shade(k as i8, RINGS.len()).expect("a shade"))
        );
        // One rect per cell of that level, plus the legend's swatch.
        assert_eq!(text.matches(&fill).count(), hist[k + 1] + 1, "level {k}");
        assert_eq!(counts.per_level[k], hist[k + 1]);
    }
}

#[test]
fn failure_section_colours_unreachable_cells_by_first_failure() {
    let dir = tmpdir("failure");
    let d = lens(1.0, 30, (40, 100));
    let sec = Section::from_grid(&d.grid, &d.levels, &d.failures, 'x', 0.0).expect("x = 0 plane");
    let mut style = SectionStyle::new("lens design", &RINGS, 12345.0);
    style.size = (1100, 760);
    for reach in [0i8, 4] {
        style.reach_level = reach;
        let path = dir.join(format!("failure_{reach}.png"));
        let counts = write_failure_section(&path, ImageFormat::Png, &sec, &style)
            .expect("write the failure view");
        let mut want = [0usize; 6];
        let mut reachable = 0;
        for (&l, &f) in sec.levels.iter().zip(&sec.failures) {
            if l >= reach {
                reachable += 1;
            } else {
                want[f as usize] += 1;
            }
        }
        assert_eq!(counts.per_code, want);
        assert_eq!(counts.reachable, reachable);
        assert_eq!(counts.other_codes, 0);
        let img = read_png(&path);
        let (nu, nv) = sec.dims();
        for iu in (0..nu).step_by(3) {
            for iv in (0..nv).step_by(3) {
                let i = iu * nv + iv;
                let (x, y) = counts.frame.to_pixel(sec.u[iu], sec.v[iv]);
                let want = if sec.levels[i] >= reach {
                    REACHABLE_COLOUR
                } else {
                    failure_colour(sec.failures[i])
                };
                assert_eq!(img.at(x, y), want, "cell ({iu}, {iv})");
            }
        }
    }
    let svg = dir.join("failure.svg");
    write_failure_section(&svg, ImageFormat::Svg, &sec, &style).expect("write the SVG");
    let text = fs::read_to_string(&svg).expect("read the SVG");
    assert!(text.starts_with("<svg") && text.contains("strut collision"));
    // Codes 1 and 2 share the actuator colour; the others differ.
    assert_eq!(failure_colour(1), failure_colour(2));
    let mut cs: Vec<_> = [1u8, 3, 4, 5].iter().map(|&c| failure_colour(c)).collect();
    cs.push(REACHABLE_COLOUR);
    cs.sort();
    cs.dedup();
    assert_eq!(cs.len(), 5);
}

#[test]
fn slab_builder_matches_from_grid() {
    let d = lens(0.5, 8, (-3, 9));
    let (_, ny, nz) = d.grid.dims();
    let slab = |ix: i64| {
        let i = (ix - d.grid.ix.0) as usize;
        let r = i * ny * nz..(i + 1) * ny * nz;
        (&d.levels[r.clone()], &d.failures[r])
    };
    for (axis, values) in [
        ('x', [-2.6, 0.0, 2.6]),
        ('y', [-4.0, 0.3, 3.9]),
        ('z', [-1.5, 0.2, 4.5]),
    ] {
        for v in values {
            let want =
                Section::from_grid(&d.grid, &d.levels, &d.failures, axis, v).expect("a plane");
            let mut b = SectionBuilder::new(&d.grid, axis, v).expect("a builder");
            // Slabs arrive out of order; each counts once.
            for ix in (d.grid.ix.0..=d.grid.ix.1).rev() {
                let (l, f) = slab(ix);
                b.push_slab(ix, l, f).expect("a slab of the grid");
                b.push_slab(ix, l, f).expect("a repeated slab");
            }
            assert!(b.is_complete());
            assert_eq!(b.finish().expect("complete"), want, "{axis} = {v}");
        }
    }
    let ix = d.grid.plane_index('x', 1.0).expect("in the grid");
    let (l, f) = slab(ix);
    let from_slab = Section::x_from_slab(&d.grid, l, f, ix).expect("a slab section");
    assert_eq!(
        from_slab,
        Section::from_grid(&d.grid, &d.levels, &d.failures, 'x', 1.0).expect("a plane")
    );

    // Incomplete sections and wrong slabs are refused.
    let mut b = SectionBuilder::new(&d.grid, 'y', 0.0).expect("a builder");
    let (l, f) = slab(0);
    b.push_slab(0, l, f).expect("a slab");
    assert!(!b.is_complete());
    assert!(matches!(b.clone().finish(), Err(SectionError(_))));
    assert!(b.push_slab(0, &l[1..], f).is_err());
    assert!(b.push_slab(d.grid.ix.1 + 1, l, f).is_err());
    assert!(SectionBuilder::new(&d.grid, 'q', 0.0).is_none());
    assert!(Section::from_grid(&d.grid, &d.levels, &d.failures, 'z', 100.0).is_none());
    assert!(Section::from_grid(&d.grid, &d.levels[1..], &d.failures, 'z', 0.0).is_none());
    assert!(Section::x_from_slab(&d.grid, &l[1..], f, 0).is_none());
}

/// Parses a legacy ASCII VTK structured-points file: the header fields and
/// every scalar array by name.
struct Vtk {
    header: Vec<String>,
    dims: (usize, usize, usize),
    origin: [f64; 3],
    spacing: [f64; 3],
    point_data: usize,
    scalars: HashMap<String, Vec<i64>>,
}

fn parse_vtk_points(text: &str) -> Vtk {
    let lines: Vec<&str> = text.lines().collect();
    let header: Vec<String> = lines[..4].iter().map(|s| s.to_string()).collect();
    let field = |key: &str| -> Vec<String> {
        let l = lines
            .iter()
            .find(|l| l.starts_with(key))
            .unwrap_or_else(|| panic!("no {key}"));
        l.split_whitespace().skip(1).map(str::to_string).collect()
    };
    let num =
        |v: &[String]| -> Vec<f64> { v.iter().map(|s| s.parse().expect("a number")).collect() };
    let d: Vec<usize> = field("DIMENSIONS")
        .iter()
        .map(|s| s.parse().expect("a count"))
        .collect();
    let o = num(&field("ORIGIN"));
    let s = num(&field("SPACING"));
    let point_data: usize = field("POINT_DATA")[0].parse().expect("a count");
    let mut scalars = HashMap::new();
    let mut i = 0;
    while i < lines.len() {
        if let Some(rest) = lines[i].strip_prefix("SCALARS ") {
            let name = rest.split_whitespace().next().expect("a name").to_string();
            assert_eq!(lines[i + 1], "LOOKUP_TABLE default");
            let mut vals = Vec::new();
            i += 2;
            while i < lines.len() && !lines[i].starts_with("SCALARS") {
                vals.extend(
                    lines[i]
                        .split_whitespace()
                        .map(|t| t.parse::<i64>().expect("an integer")),
                );
                i += 1;
            }
            scalars.insert(name, vals);
        } else {
            i += 1;
        }
    }
    Vtk {
        header,
        dims: (d[0], d[1], d[2]),
        origin: [o[0], o[1], o[2]],
        spacing: [s[0], s[1], s[2]],
        point_data,
        scalars,
    }
}

#[test]
fn vtk_structured_points_hold_the_levels_x_fastest() {
    let dir = tmpdir("vtk");
    let d = lens(2.0, 6, (-2, 7));
    let path = dir.join("workspace.vtk");
    write_vtk_structured_points(&path, &d.grid, &d.levels, Some(&d.failures)).expect("write VTK");
    let v = parse_vtk_points(&fs::read_to_string(&path).expect("read VTK"));
    assert_eq!(v.header[0], "# vtk DataFile Version 3.0");
    assert_eq!(v.header[2], "ASCII");
    assert_eq!(v.header[3], "DATASET STRUCTURED_POINTS");
    let (nx, ny, nz) = d.grid.dims();
    assert_eq!(v.dims, (nx, ny, nz));
    assert_eq!(v.origin, [-8.0, -12.0, -4.0]);
    assert_eq!(v.spacing, [2.0; 3]);
    assert_eq!(v.point_data, nx * ny * nz);
    let lev = &v.scalars["level"];
    let fail = &v.scalars["first_failure"];
    assert_eq!(lev.len(), v.point_data);
    assert_eq!(fail.len(), v.point_data);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let vtk = i + nx * (j + ny * k);
                let ours = (i * ny + j) * nz + k;
                assert_eq!(lev[vtk], d.levels[ours] as i64, "node ({i}, {j}, {k})");
                assert_eq!(fail[vtk], d.failures[ours] as i64);
            }
        }
    }
    // Without failures there is one field; wrong lengths are refused.
    write_vtk_structured_points(&path, &d.grid, &d.levels, None).expect("write VTK");
    let v = parse_vtk_points(&fs::read_to_string(&path).expect("read VTK"));
    assert_eq!(v.scalars.len(), 1);
    let err = write_vtk_structured_points(&path, &d.grid, &d.levels[1..], None).expect_err("short");
    assert!(err.to_string().contains("workspace.vtk"), "{err}");
    no_temp_files(&dir);
}

#[test]
fn ply_holds_the_reachable_points() {
    let dir = tmpdir("ply");
    let d = lens(1.0, 9, (0, 14));
    let (pts, lev) = grid_points(&d.grid, &d.levels, -1).expect("all nodes");
    assert_eq!(pts.len(), d.levels.len());
    let path = dir.join("workspace.ply");
    let n = write_ply_points(&path, &pts, &lev).expect("write PLY");
    let reachable: Vec<usize> = (0..lev.len()).filter(|&i| lev[i] >= 0).collect();
    assert_eq!(n, reachable.len());
    let text = fs::read_to_string(&path).expect("read PLY");
    let (head, body) = text.split_once("end_header\n").expect("a PLY header");
    let head: Vec<&str> = head.lines().collect();
    assert_eq!(head[0], "ply");
    assert_eq!(head[1], "format ascii 1.0");
    let count: usize = head
        .iter()
        .find_map(|l| l.strip_prefix("element vertex "))
        .expect("a vertex count")
        .parse()
        .expect("a number");
    assert_eq!(count, n);
    assert_eq!(head.iter().filter(|l| l.starts_with("property")).count(), 7);
    let rows: Vec<&str> = body.lines().collect();
    assert_eq!(rows.len(), count);
    for (row, &i) in rows.iter().zip(&reachable) {
        let f: Vec<f64> = row
            .split_whitespace()
            .map(|t| t.parse().expect("a number"))
            .collect();
        assert_eq!(f.len(), 7);
        assert_eq!([f[0], f[1], f[2]], pts[i]);
        assert_eq!(f[3], lev[i] as f64);
    }
    assert!(write_ply_points(&path, &pts[1..], &lev).is_err());
    assert!(write_ply_points(&path, &[[f64::NAN, 0.0, 0.0]], &[0]).is_err());
}

#[test]
fn vtk_hexapod_has_struts_polygons_and_guideways() {
    let dir = tmpdir("hexapod");
    let ring = |r: f64, z: f64, phase: f64| -> [[f64; 3]; 6] {
        std::array::from_fn(|i| {
            let a = (phase + 120.0 * (i / 2) as f64 + if i % 2 == 0 { -15.0 } else { 15.0 })
                .to_radians();
            [r * a.cos(), r * a.sin(), z]
        })
    };
    for model2 in [false, true] {
        let base = ring(50.0, if model2 { 20.0 } else { 0.0 }, 0.0);
        let feet = ring(75.0, 0.0, 0.0);
        let tops = ring(10.0, 45.0, 0.0);
        let guideways = model2.then(|| std::array::from_fn(|i| (feet[i], tops[i])));
        let h = HexapodLines {
            base,
            platform_world: ring(25.0, 60.0, 60.0),
            guideways,
        };
        let path = dir.join(format!("hexapod{}.vtk", if model2 { 2 } else { 1 }));
        write_vtk_hexapod(&path, &h).expect("write the hexapod");
        let text = fs::read_to_string(&path).expect("read VTK");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "# vtk DataFile Version 3.0");
        assert_eq!(lines[3], "DATASET POLYDATA");
        let np: usize = lines[4]
            .split_whitespace()
            .nth(1)
            .expect("a count")
            .parse()
            .expect("a number");
        assert_eq!(np, if model2 { 24 } else { 12 });
        let pts: Vec<Vec<f64>> = lines[5..5 + np]
            .iter()
            .map(|l| {
                l.split_whitespace()
                    .map(|t| t.parse().expect("a number"))
                    .collect()
            })
            .collect();
        assert_eq!(pts[0], base[0].to_vec());
        let head: Vec<usize> = lines[5 + np]
            .split_whitespace()
            .skip(1)
            .map(|t| t.parse().expect("n"))
            .collect();
        let n_lines = if model2 { 14 } else { 8 };
        assert_eq!(head[0], n_lines);
        let cells: Vec<Vec<usize>> = lines[6 + np..6 + np + n_lines]
            .iter()
            .map(|l| {
                l.split_whitespace()
                    .map(|t| t.parse().expect("an index"))
                    .collect()
            })
            .collect();
        assert_eq!(cells.iter().map(|c| c.len()).sum::<usize>(), head[1]);
        for (i, c) in cells.iter().enumerate() {
            assert_eq!(c[0], c.len() - 1);
            assert!(c[1..].iter().all(|&p| p < np));
            if i < 6 {
                assert_eq!(&c[1..], &[i, i + 6], "strut {i}");
            }
        }
        // Closed polygons: base then platform.
        assert_eq!(cells[6][1], cells[6][7]);
        assert_eq!(cells[7][1..], [6, 7, 8, 9, 10, 11, 6]);
        let rest = &lines[6 + np + n_lines..];
        assert_eq!(rest[0], format!("CELL_DATA {n_lines}"));
        let parts: Vec<i32> = rest[3..]
            .iter()
            .map(|t| t.parse().expect("a part"))
            .collect();
        let mut want = vec![0, 0, 0, 0, 0, 0, 1, 2];
        if model2 {
            want.extend([3; 6]);
        }
        assert_eq!(parts, want);
    }
}

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn error_and_line_plots() {
    let dir = tmpdir("error");
    // 4 s at 500 Hz, errors near 1e-14 with a jump like Fig. 5 and a few
    // exact zeros and a NaN gap.
    let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.002).collect();
    let mut seed = 7u64;
    let mut series = Vec::new();
    for (name, scale) in [("α", 1e-14), ("β", 3e-14), ("γ", 1e-15)] {
        let ys: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, &tt)| {
                if i % 400 == 17 {
                    0.0
                } else if name == "β" && (1200..1210).contains(&i) {
                    f64::NAN
                } else {
                    let jump = if (1.2..2.6).contains(&tt) && name != "γ" {
                        1e9
                    } else {
                        1.0
                    };
                    scale * jump * (1.0 + 9.0 * lcg(&mut seed))
                }
            })
            .collect();
        series.push((name.to_string(), ys));
    }
    let png_path = dir.join("angles.png");
    write_error_plot(
        &png_path,
        ImageFormat::Png,
        "Absolute angle error, movement B",
        &t,
        &series,
        "|error| [°]",
        (1000, 600),
    )
    .expect("write the error plot");
    let img = read_png(&png_path);
    assert_eq!((img.width, img.height), (1000, 600));
    let svg_path = dir.join("angles.svg");
    write_error_plot(
        &svg_path,
        ImageFormat::Svg,
        "Absolute angle error, movement B",
        &t,
        &series,
        "|error| [°]",
        (900, 500),
    )
    .expect("write the error plot");
    let text = fs::read_to_string(&svg_path).expect("read the SVG");
    assert!(text.starts_with("<svg"));
    assert!(text.contains("Absolute angle error, movement B"));
    assert!(text.contains("values ≤ 0 drawn at 1e-17"));
    assert!(text.contains("1e-14"), "a label at every decade");

    let margin: Vec<(String, Vec<f64>)> = vec![(
        "margin to the nearest other assembly".into(),
        t.iter().map(|&x| 2.0 + (3.0 * x).sin()).collect(),
    )];
    let lp = dir.join("margin.png");
    write_line_plot(
        &lp,
        ImageFormat::Png,
        "Assembly-mode margin",
        "time t [s]",
        &t,
        &margin,
        "margin",
        (800, 500),
    )
    .expect("write the line plot");
    assert_eq!((read_png(&lp).width, read_png(&lp).height), (800, 500));
    write_line_plot(
        dir.join("margin.svg"),
        ImageFormat::Svg,
        "Assembly-mode margin",
        "time t [s]",
        &t,
        &margin,
        "margin",
        (800, 500),
    )
    .expect("write the line plot");

    // Mismatched lengths and silly sizes are refused with the path named.
    let short = vec![("x".to_string(), vec![1.0; 3])];
    let err = write_error_plot(
        &png_path,
        ImageFormat::Png,
        "t",
        &t,
        &short,
        "e",
        (800, 500),
    )
    .expect_err("short");
    assert!(
        matches!(err, PlotError::Input { .. }) && err.to_string().contains("angles.png"),
        "{err}"
    );
    let err = write_error_plot(&png_path, ImageFormat::Png, "t", &t, &series, "e", (10, 10))
        .expect_err("tiny");
    assert!(err.to_string().contains("angles.png"));
    // A folder where the file should go.
    let err = write_line_plot(
        &dir,
        ImageFormat::Png,
        "t",
        "x",
        &t,
        &margin,
        "m",
        (800, 500),
    )
    .expect_err("a folder");
    assert!(matches!(err, PlotError::Io { .. }), "{err}");
    no_temp_files(&dir);
}

#[test]
fn sweep_plots() {
    let dir = tmpdir("sweep");
    let series: Vec<(String, Vec<(f64, f64)>)> = [40.0f64, 45.0, 50.0, 55.0]
        .iter()
        .map(|&r1| {
            let pts = (0..7)
                .map(|i| {
                    let lmax = 80.0 + 5.0 * i as f64;
                    (
                        lmax,
                        1e3 * (lmax - 70.0) * (r1 / 50.0).powi(2) - 20.0 * (r1 - 45.0).powi(2),
                    )
                })
                .collect();
            (format!("r1 = {r1}"), pts)
        })
        .collect();
    let p = dir.join("sweep.png");
    write_sweep_plot(
        &p,
        ImageFormat::Png,
        "lmax",
        &series,
        "V(ϑmax = 20°)",
        "Volume against lmax",
        (900, 600),
    )
    .expect("write the sweep plot");
    assert_eq!(read_png(&p).width, 900);
    let s = dir.join("sweep.svg");
    write_sweep_plot(
        &s,
        ImageFormat::Svg,
        "lmax",
        &series,
        "V(ϑmax = 20°)",
        "Volume against lmax",
        (900, 600),
    )
    .expect("write the sweep plot");
    let text = fs::read_to_string(&s).expect("read the SVG");
    assert!(
        text.starts_with("<svg")
            && text.contains("Volume against lmax")
            && text.contains("r1 = 55")
    );
    // An empty sweep still draws axes.
    write_sweep_plot(
        dir.join("empty.png"),
        ImageFormat::Png,
        "lmax",
        &[],
        "V",
        "nothing",
        (400, 300),
    )
    .expect("empty");
}
