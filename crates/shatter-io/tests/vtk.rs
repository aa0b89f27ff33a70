//! The VTK writer read back by a small parser of our own (base64 header and
//! values checked exactly), and, when `SHATTER_PYTHON` is set, by meshio through
//! `scripts/check_vtk.py`.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;
use shatter_io::vtk::{
    CellKind, Encoding, PvdSeries, UnstructuredGrid, VtkError, write_lines, write_spheres,
};

/// A fresh, empty directory for one test.
fn scratch_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("vtk-{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// Files in `dir`, sorted; used to show no temporary file is left behind.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Value of `name="..."` inside an opening tag.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

/// A decoded `<DataArray>`: its opening tag and its values as f64 (exact for
/// every type we write).
struct Array {
    tag: String,
    values: Vec<f64>,
}

/// Finds the `DataArray` named `name` and decodes it, checking the UInt64
/// byte-count header of binary arrays.
fn read_array(xml: &str, name: &str) -> Array {
    let at = xml
        .find(&format!("Name=\"{name}\""))
        .unwrap_or_else(|| panic!("no array {name}"));
    let start = xml[..at].rfind("<DataArray").unwrap();
    let tag_end = start + xml[start..].find('>').unwrap();
    let tag = &xml[start..tag_end];
    let body_end = tag_end + xml[tag_end..].find("</DataArray>").unwrap();
    let body = xml[tag_end + 1..body_end].trim();
    let kind = attribute(tag, "type").unwrap();
    let values = match attribute(tag, "format").unwrap() {
        "ascii" => body
            .split_ascii_whitespace()
            .map(|v| v.parse().unwrap())
            .collect(),
        "binary" => {
            let bytes = BASE64.decode(body).unwrap();
            let header = u64::from_le_bytes(bytes[..8].try_into().unwrap());
            let data = &bytes[8..];
            assert_eq!(header as usize, data.len(), "byte-count header of {name}");
            match kind {
                "Float64" => data
                    .chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                    .collect(),
                "Int64" => data
                    .chunks_exact(8)
                    .map(|c| i64::from_le_bytes(c.try_into().unwrap()) as f64)
                    .collect(),
                "Int32" => data
                    .chunks_exact(4)
                    .map(|c| f64::from(i32::from_le_bytes(c.try_into().unwrap())))
                    .collect(),
                "UInt8" => data.iter().map(|&b| f64::from(b)).collect(),
                other => panic!("unexpected type {other}"),
            }
        }
        other => panic!("unexpected format {other}"),
    };
    Array {
        tag: tag.to_string(),
        values,
    }
}

/// Every cell kind and every kind of data array, with values that need all
/// 17 significant digits.
fn sample_grid() -> UnstructuredGrid {
    let mut grid = UnstructuredGrid::new();
    let a = grid.add_point([0.0, 0.0, 0.0]);
    let b = grid.add_point([1.0, 0.1, -0.0]);
    let c = grid.add_point([1.0 / 3.0, 2.0, 1e-300]);
    let d = grid.add_point([-7.5, 1e20, f64::MIN_POSITIVE]);
    grid.add_cell(CellKind::Polygon, &[a, b, c]);
    grid.add_cell(CellKind::Line, &[c, d]);
    grid.add_cell(CellKind::Vertex, &[d]);
    grid.point_data_scalar_f64("radius", vec![0.5, 0.25, 0.1, std::f64::consts::PI]);
    grid.point_data_vector_f64(
        "velocity",
        vec![[1.0, 2.0, 3.0], [-1.0, 0.0, 0.5], [0.0; 3], [9.0, 8.0, 7.0]],
    );
    grid.point_data_i32("fragment", vec![0, 0, -1, i32::MAX]);
    grid.cell_data_scalar_f64("strain", vec![1e-9, 0.2, -0.3]);
    grid.cell_data_vector_f64("normal", vec![[0.0, 0.0, 1.0]; 3]);
    grid.cell_data_i32("intact", vec![1, 0, 1]);
    grid
}

fn assert_sample_grid(xml: &str) {
    assert!(xml.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\""));
    assert!(xml.contains("header_type=\"UInt64\"") && xml.contains("byte_order=\"LittleEndian\""));
    assert!(xml.contains("<Piece NumberOfPoints=\"4\" NumberOfCells=\"3\">"));
    let points = read_array(xml, "Points");
    assert_eq!(attribute(&points.tag, "NumberOfComponents"), Some("3"));
    let expected: Vec<f64> = [
        [0.0, 0.0, 0.0],
        [1.0, 0.1, -0.0],
        [1.0 / 3.0, 2.0, 1e-300],
        [-7.5, 1e20, f64::MIN_POSITIVE],
    ]
    .concat();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&points.values), bits(&expected), "points bit for bit");
    assert_eq!(
        read_array(xml, "connectivity").values,
        [0., 1., 2., 2., 3., 3.]
    );
    assert_eq!(read_array(xml, "offsets").values, [3., 5., 6.]);
    assert_eq!(read_array(xml, "types").values, [7., 3., 1.]);
    let radius = read_array(xml, "radius");
    assert_eq!(attribute(&radius.tag, "type"), Some("Float64"));
    assert_eq!(radius.values, [0.5, 0.25, 0.1, std::f64::consts::PI]);
    let velocity = read_array(xml, "velocity");
    assert_eq!(attribute(&velocity.tag, "NumberOfComponents"), Some("3"));
    assert_eq!(velocity.values.len(), 12);
    assert_eq!(velocity.values[3..6], [-1.0, 0.0, 0.5]);
    let fragment = read_array(xml, "fragment");
    assert_eq!(attribute(&fragment.tag, "type"), Some("Int32"));
    assert_eq!(fragment.values, [0., 0., -1., f64::from(i32::MAX)]);
    assert_eq!(read_array(xml, "strain").values, [1e-9, 0.2, -0.3]);
    assert_eq!(read_array(xml, "normal").values.len(), 9);
    assert_eq!(read_array(xml, "intact").values, [1., 0., 1.]);
    // Point arrays sit in <PointData>, cell arrays in <CellData>.
    let cell_data = xml.find("<CellData>").unwrap();
    assert!(xml.find("Name=\"fragment\"").unwrap() < cell_data);
    assert!(xml.find("Name=\"intact\"").unwrap() > cell_data);
}

#[test]
fn base64_grid_reads_back_exactly() {
    let dir = scratch_dir("base64");
    let path = dir.join("grid.vtu");
    sample_grid().write(&path, Encoding::Base64).unwrap();
    let xml = fs::read_to_string(&path).unwrap();
    assert!(!xml.contains("format=\"ascii\""));
    assert_sample_grid(&xml);
    assert_eq!(listing(&dir), ["grid.vtu"], "no temporary file left");
}

#[test]
fn ascii_grid_reads_back_exactly() {
    let path = scratch_dir("ascii").join("grid.vtu");
    sample_grid().write(&path, Encoding::Ascii).unwrap();
    let xml = fs::read_to_string(&path).unwrap();
    assert!(!xml.contains("format=\"binary\""));
    assert_sample_grid(&xml);
}

#[test]
fn same_grid_gives_identical_bytes() {
    let dir = scratch_dir("determinism");
    for encoding in [Encoding::Base64, Encoding::Ascii] {
        sample_grid().write(&dir.join("a.vtu"), encoding).unwrap();
        sample_grid().write(&dir.join("b.vtu"), encoding).unwrap();
        assert_eq!(
            fs::read(dir.join("a.vtu")).unwrap(),
            fs::read(dir.join("b.vtu")).unwrap()
        );
    }
}

#[test]
fn rewriting_replaces_the_file() {
    let dir = scratch_dir("rewrite");
    let path = dir.join("grid.vtu");
    sample_grid().write(&path, Encoding::Base64).unwrap();
    let mut small = UnstructuredGrid::new();
    small.add_point([1.0, 2.0, 3.0]);
    small.add_cell(CellKind::Vertex, &[0]);
    small.write(&path, Encoding::Base64).unwrap();
    let xml = fs::read_to_string(&path).unwrap();
    assert!(xml.contains("NumberOfPoints=\"1\" NumberOfCells=\"1\""));
    assert_eq!(listing(&dir), ["grid.vtu"]);
}

#[test]
fn wrong_array_length_is_refused_and_nothing_written() {
    let dir = scratch_dir("bad-length");
    let mut grid = sample_grid();
    grid.point_data_scalar_f64("short", vec![1.0]);
    let err = grid
        .write(&dir.join("bad.vtu"), Encoding::Base64)
        .unwrap_err();
    assert!(matches!(
        err,
        VtkError::ArrayLength {
            got: 1,
            expected: 4,
            ..
        }
    ));
    assert_eq!(
        err.to_string(),
        "point data array `short` has 1 entries, expected 4"
    );
    let mut grid = sample_grid();
    grid.cell_data_i32("long", vec![0; 4]);
    assert!(grid.write(&dir.join("bad.vtu"), Encoding::Base64).is_err());
    assert!(listing(&dir).is_empty());
}

#[test]
fn cell_beyond_the_points_is_refused() {
    let dir = scratch_dir("bad-index");
    let mut grid = UnstructuredGrid::new();
    grid.add_point([0.0; 3]);
    grid.add_cell(CellKind::Line, &[0, 5]);
    let err = grid
        .write(&dir.join("bad.vtu"), Encoding::Base64)
        .unwrap_err();
    assert!(matches!(
        err,
        VtkError::PointIndex {
            cell: 0,
            index: 5,
            points: 1
        }
    ));
    assert!(listing(&dir).is_empty());
}

#[test]
#[should_panic(expected = "a Line cell cannot have 3 points")]
fn line_with_three_points_panics() {
    UnstructuredGrid::new().add_cell(CellKind::Line, &[0, 1, 2]);
}

#[test]
fn array_names_are_escaped() {
    let path = scratch_dir("escape").join("grid.vtu");
    let mut grid = UnstructuredGrid::new();
    grid.add_point([0.0; 3]);
    grid.point_data_scalar_f64("a<b & \"c\"", vec![1.0]);
    grid.write(&path, Encoding::Ascii).unwrap();
    let xml = fs::read_to_string(&path).unwrap();
    assert!(xml.contains("Name=\"a&lt;b &amp; &quot;c&quot;\""));
}

#[test]
fn spheres_and_lines_wrappers() {
    let dir = scratch_dir("wrappers");
    let centres = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let spheres = dir.join("particles.vtu");
    write_spheres(
        &spheres,
        &centres,
        &[0.5; 3],
        &[[0.0, 0.0, -1.0]; 3],
        &[0, 0, 1],
        Encoding::Base64,
    )
    .unwrap();
    let xml = fs::read_to_string(&spheres).unwrap();
    assert_eq!(read_array(&xml, "types").values, [1.0; 3]);
    assert_eq!(read_array(&xml, "connectivity").values, [0., 1., 2.]);
    assert_eq!(read_array(&xml, "fragment").values, [0., 0., 1.]);
    assert_eq!(read_array(&xml, "velocity").values.len(), 9);

    let beams = dir.join("beams.vtu");
    let strain = [0.01, -0.02];
    write_lines(
        &beams,
        &centres,
        &[(0, 1), (1, 2)],
        &[("strain", &strain)],
        &[("intact", &[1, 0])],
        Encoding::Base64,
    )
    .unwrap();
    let xml = fs::read_to_string(&beams).unwrap();
    assert!(xml.contains("NumberOfPoints=\"3\" NumberOfCells=\"2\""));
    assert_eq!(read_array(&xml, "connectivity").values, [0., 1., 1., 2.]);
    assert_eq!(read_array(&xml, "types").values, [3., 3.]);
    assert_eq!(read_array(&xml, "strain").values, strain);
    assert_eq!(read_array(&xml, "intact").values, [1., 0.]);

    let err = write_spheres(
        &spheres,
        &centres,
        &[0.5; 2],
        &[[0.0; 3]; 3],
        &[0; 3],
        Encoding::Base64,
    );
    assert!(matches!(err, Err(VtkError::ArrayLength { .. })));
}

/// The `file` attributes of a `.pvd`, in order.
fn pvd_files(pvd: &Path) -> Vec<String> {
    let xml = fs::read_to_string(pvd).unwrap();
    assert!(xml.contains("<VTKFile type=\"Collection\""));
    assert!(
        xml.trim_end().ends_with("</VTKFile>"),
        "complete after every add"
    );
    xml.lines()
        .filter(|l| l.starts_with("<DataSet "))
        .map(|l| attribute(l, "file").unwrap().to_string())
        .collect()
}

#[test]
fn pvd_series_is_valid_after_every_snapshot() {
    let dir = scratch_dir("pvd");
    let pvd = dir.join("particles.pvd");
    let mut series = PvdSeries::new(&pvd).unwrap();
    assert!(series.is_empty());
    assert!(
        pvd_files(&pvd).is_empty(),
        "an empty series is written at once"
    );
    for (k, time) in [0.0, 2.5e-6, 1e-3].into_iter().enumerate() {
        series
            .add(time, Path::new("vtk").join(format!("particles_{k:06}.vtu")))
            .unwrap();
        assert_eq!(series.len(), k + 1);
        assert_eq!(pvd_files(&pvd).len(), k + 1);
    }
    let xml = fs::read_to_string(&pvd).unwrap();
    assert!(xml.contains(
        "<DataSet timestep=\"2.5e-6\" group=\"\" part=\"0\" file=\"vtk/particles_000001.vtu\"/>"
    ));
    assert!(xml.contains("timestep=\"0.001\""));
    assert_eq!(listing(&dir), ["particles.pvd"]);
}

/// A run directory with two particle and two beam snapshots, plus a 2D
/// polygon series, written as a run would write them.
fn write_sample_run(run: &Path) {
    let vtk = run.join("vtk");
    fs::create_dir_all(&vtk).unwrap();
    let mut particles = PvdSeries::new(vtk.join("particles.pvd")).unwrap();
    let mut beams = PvdSeries::new(vtk.join("beams.pvd")).unwrap();
    let mut grains = PvdSeries::new(vtk.join("grains.pvd")).unwrap();
    let n = 5;
    for step in 0..2u32 {
        let time = f64::from(step) * 1e-6;
        let centres: Vec<[f64; 3]> = (0..n).map(|i| [i as f64, 0.5 * i as f64, 0.0]).collect();
        let file = format!("particles_{step:06}.vtu");
        write_spheres(
            &vtk.join(&file),
            &centres,
            &vec![0.5; n],
            &vec![[0.0, 0.0, -f64::from(step)]; n],
            &(0..n as i32).collect::<Vec<_>>(),
            Encoding::Base64,
        )
        .unwrap();
        particles.add(time, &file).unwrap();

        let lines: Vec<(u32, u32)> = (0..n as u32 - 1).map(|i| (i, i + 1)).collect();
        let strain = vec![1e-4; lines.len()];
        let intact = vec![1; lines.len()];
        let file = format!("beams_{step:06}.vtu");
        write_lines(
            &vtk.join(&file),
            &centres,
            &lines,
            &[("strain", &strain)],
            &[("intact", &intact)],
            Encoding::Base64,
        )
        .unwrap();
        beams.add(time, &file).unwrap();

        let mut grid = UnstructuredGrid::new();
        grid.set_points(vec![
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.5, 0.0],
        ]);
        grid.add_cell(CellKind::Polygon, &[0, 1, 2, 3]);
        grid.add_cell(CellKind::Polygon, &[1, 4, 2]);
        grid.cell_data_i32("grain", vec![0, 1]);
        let file = format!("grains_{step:06}.vtu");
        let encoding = if step == 0 {
            Encoding::Ascii
        } else {
            Encoding::Base64
        };
        grid.write(&vtk.join(&file), encoding).unwrap();
        grains.add(time, &file).unwrap();
    }
}

fn check_vtk(python: &str, run: &Path, options: &[&str]) -> std::process::Output {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/check_vtk.py");
    Command::new(python)
        .arg(script)
        .arg(run)
        .args(options)
        .output()
        .expect("cannot start $SHATTER_PYTHON")
}

/// Ignored by a plain `cargo test`; `-- --include-ignored` (what `.ci/run`
/// calls) runs it, and it fails when `SHATTER_PYTHON` is not set.
#[test]
#[ignore = "needs SHATTER_PYTHON, a Python with scripts/requirements-ci.txt (.ci/run sets it)"]
fn meshio_reads_the_run_directory() {
    let python = std::env::var("SHATTER_PYTHON").expect(
        "SHATTER_PYTHON is not set: this test needs a Python with scripts/requirements-ci.txt",
    );
    let run = scratch_dir("meshio-run");
    write_sample_run(&run);
    let expectations = [
        "--expect-series",
        "particles,beams,grains",
        "--expect-points",
        "5",
        "--expect-point-arrays",
        "radius,velocity,fragment",
        "--expect-cell-arrays",
        "strain,intact",
        "--expect-polygon-cell-arrays",
        "grain",
    ];
    let out = check_vtk(&python, &run, &expectations);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "check_vtk failed:\n{stdout}\n{stderr}"
    );
    assert!(
        stdout.contains("particles points=5 cells[vertex=5]"),
        "{stdout}"
    );
    assert!(stdout.contains("lines points=5 cells[line=4]"), "{stdout}");
    assert!(stdout.trim_end().ends_with("OK"));

    // The checker must catch wrong expectations, or passing it means nothing.
    for wrong in [
        &["--expect-points", "6"][..],
        &["--expect-point-arrays", "radius,mass"],
        &["--expect-cell-arrays", "strain,force"],
        &["--min-files", "3"],
    ] {
        let out = check_vtk(&python, &run, wrong);
        assert_eq!(out.status.code(), Some(1), "{wrong:?} should fail");
    }
}
