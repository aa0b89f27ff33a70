//! A small VTK XML writer: `.vtu` unstructured grids and `.pvd` time series
//! that ParaView, OVITO and meshio open.
//!
//! Written by us (docs/architecture.md, "Dependencies"): the format needs only points, three cell kinds and
//! named data arrays, and vtkio's XML support is unmaintained. Files are built in
//! memory and written atomically, so a reader never sees half a snapshot.
//!
//! # Format
//! `VTKFile version="1.0"`, `byte_order="LittleEndian"`, `header_type="UInt64"`.
//! With [`Encoding::Base64`] each `DataArray` is `format="binary"`: one base64
//! block that encodes an 8-byte little-endian byte count followed by the raw
//! little-endian values (for uncompressed inline data VTK encodes header and data
//! together, not as two blocks). Connectivity and offsets are `Int64`, cell types
//! `UInt8`.

use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;

use crate::rundir::{format_f64, write_atomic};

/// VTK cell kinds used by shatter; the discriminant is the VTK cell-type code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum CellKind {
    /// `VTK_VERTEX`: one point (a sphere centre).
    Vertex = 1,
    /// `VTK_LINE`: two points (a beam between two particle centres).
    Line = 3,
    /// `VTK_POLYGON`: three or more points in order (a Voronoi grain).
    Polygon = 7,
}

/// How `DataArray` contents are written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Encoding {
    /// Inline base64 binary (`format="binary"`): exact, compact, and well-formed
    /// XML, which meshio requires (it refuses raw appended data).
    #[default]
    Base64,
    /// Human-readable text (`format="ascii"`), for debugging small files.
    /// VTK cannot read `NaN` or `inf` in this form; use `Base64` for those.
    Ascii,
}

/// What can go wrong when writing a VTK file.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    /// The file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// A data array does not have one value (or vector) per point or cell.
    #[error("{location} array `{name}` has {got} entries, expected {expected}")]
    ArrayLength {
        /// `"point data"` or `"cell data"`.
        location: &'static str,
        /// Name of the array.
        name: String,
        /// Number of tuples given.
        got: usize,
        /// Number of points or cells in the grid.
        expected: usize,
    },
    /// A cell refers to a point that does not exist.
    #[error("cell {cell} refers to point {index}, but the grid has {points} points")]
    PointIndex {
        /// Index of the offending cell.
        cell: usize,
        /// The out-of-range point index.
        index: i64,
        /// Number of points in the grid.
        points: usize,
    },
}

/// Values of one named data array.
#[derive(Clone, Debug)]
enum Values {
    F64(Vec<f64>),
    I32(Vec<i32>),
}

/// One named point- or cell-data array with 1 or 3 components.
#[derive(Clone, Debug)]
struct DataArray {
    name: String,
    components: usize,
    values: Values,
}

impl DataArray {
    fn tuples(&self) -> usize {
        let len = match &self.values {
            Values::F64(v) => v.len(),
            Values::I32(v) => v.len(),
        };
        len / self.components
    }
}

/// Borrowed view of array contents, so points, topology and data share one writer.
#[derive(Clone, Copy)]
enum Slice<'a> {
    F64(&'a [f64]),
    I32(&'a [i32]),
    I64(&'a [i64]),
    U8(&'a [u8]),
}

impl Slice<'_> {
    fn vtk_type(self) -> &'static str {
        match self {
            Slice::F64(_) => "Float64",
            Slice::I32(_) => "Int32",
            Slice::I64(_) => "Int64",
            Slice::U8(_) => "UInt8",
        }
    }
}

/// A VTK unstructured grid (`.vtu`) built point by point and cell by cell.
///
/// Lengths of data arrays and point indices of cells are checked by
/// [`write`](Self::write), so points may be added after the data.
#[derive(Clone, Debug, Default)]
pub struct UnstructuredGrid {
    points: Vec<[f64; 3]>,
    connectivity: Vec<i64>,
    offsets: Vec<i64>,
    types: Vec<u8>,
    point_data: Vec<DataArray>,
    cell_data: Vec<DataArray>,
}

impl UnstructuredGrid {
    /// An empty grid.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a point and returns its index, for use in [`add_cell`](Self::add_cell).
    ///
    /// # Panics
    /// If the grid already has `u32::MAX` points.
    pub fn add_point(&mut self, point: [f64; 3]) -> u32 {
        let index = u32::try_from(self.points.len()).expect("more than u32::MAX points");
        self.points.push(point);
        index
    }

    /// Replaces all points.
    pub fn set_points(&mut self, points: Vec<[f64; 3]>) {
        self.points = points;
    }

    /// Number of points.
    pub fn num_points(&self) -> usize {
        self.points.len()
    }

    /// Number of cells.
    pub fn num_cells(&self) -> usize {
        self.types.len()
    }

    /// Appends a cell of `kind` over the given point indices.
    ///
    /// # Panics
    /// If the number of points does not fit the kind: 1 for `Vertex`, 2 for
    /// `Line`, at least 3 for `Polygon`.
    pub fn add_cell(&mut self, kind: CellKind, points: &[u32]) {
        let fits = match kind {
            CellKind::Vertex => points.len() == 1,
            CellKind::Line => points.len() == 2,
            CellKind::Polygon => points.len() >= 3,
        };
        assert!(fits, "a {kind:?} cell cannot have {} points", points.len());
        self.connectivity
            .extend(points.iter().map(|&p| i64::from(p)));
        // VTK offsets mark the end of each cell in `connectivity`.
        self.offsets.push(self.connectivity.len() as i64);
        self.types.push(kind as u8);
    }

    /// Adds a scalar `Float64` array with one value per point.
    pub fn point_data_scalar_f64(&mut self, name: impl Into<String>, values: Vec<f64>) {
        self.point_data.push(scalar_f64(name, values));
    }

    /// Adds a 3-component `Float64` array with one vector per point.
    pub fn point_data_vector_f64(&mut self, name: impl Into<String>, values: Vec<[f64; 3]>) {
        self.point_data.push(vector_f64(name, values));
    }

    /// Adds an `Int32` array with one value per point.
    pub fn point_data_i32(&mut self, name: impl Into<String>, values: Vec<i32>) {
        self.point_data.push(scalar_i32(name, values));
    }

    /// Adds a scalar `Float64` array with one value per cell.
    pub fn cell_data_scalar_f64(&mut self, name: impl Into<String>, values: Vec<f64>) {
        self.cell_data.push(scalar_f64(name, values));
    }

    /// Adds a 3-component `Float64` array with one vector per cell.
    pub fn cell_data_vector_f64(&mut self, name: impl Into<String>, values: Vec<[f64; 3]>) {
        self.cell_data.push(vector_f64(name, values));
    }

    /// Adds an `Int32` array with one value per cell.
    pub fn cell_data_i32(&mut self, name: impl Into<String>, values: Vec<i32>) {
        self.cell_data.push(scalar_i32(name, values));
    }

    /// Checks the grid and writes it atomically to `path` (temporary file in the
    /// same directory, then rename): an interrupted write leaves the old file or
    /// none, never a truncated one.
    pub fn write(&self, path: &Path, encoding: Encoding) -> Result<(), VtkError> {
        self.check()?;
        let xml = self.to_xml(encoding);
        write_atomic(path, xml.as_bytes()).map_err(|source| VtkError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    fn check(&self) -> Result<(), VtkError> {
        let points = self.points.len();
        let cells = self.types.len();
        for (location, arrays, expected) in [
            ("point data", &self.point_data, points),
            ("cell data", &self.cell_data, cells),
        ] {
            if let Some(array) = arrays.iter().find(|a| a.tuples() != expected) {
                return Err(VtkError::ArrayLength {
                    location,
                    name: array.name.clone(),
                    got: array.tuples(),
                    expected,
                });
            }
        }
        let mut start = 0;
        for (cell, &end) in self.offsets.iter().enumerate() {
            let end = end as usize;
            if let Some(&index) = self.connectivity[start..end]
                .iter()
                .find(|&&i| i as usize >= points)
            {
                return Err(VtkError::PointIndex {
                    cell,
                    index,
                    points,
                });
            }
            start = end;
        }
        Ok(())
    }

    /// The whole file as a string; base64 keeps it valid UTF-8.
    fn to_xml(&self, encoding: Encoding) -> String {
        let mut out = String::with_capacity(self.estimated_size(encoding));
        let mut scratch = Vec::new();
        out.push_str("<?xml version=\"1.0\"?>\n");
        out.push_str(
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
        );
        out.push_str("<UnstructuredGrid>\n");
        let _ = writeln!(
            out,
            "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
            self.points.len(),
            self.types.len()
        );
        for (tag, arrays) in [
            ("PointData", &self.point_data),
            ("CellData", &self.cell_data),
        ] {
            let _ = writeln!(out, "<{tag}>");
            for array in arrays {
                let values = match &array.values {
                    Values::F64(v) => Slice::F64(v),
                    Values::I32(v) => Slice::I32(v),
                };
                write_array(
                    &mut out,
                    &mut scratch,
                    &array.name,
                    array.components,
                    values,
                    encoding,
                );
            }
            let _ = writeln!(out, "</{tag}>");
        }
        out.push_str("<Points>\n");
        let points = Slice::F64(self.points.as_flattened());
        write_array(&mut out, &mut scratch, "Points", 3, points, encoding);
        out.push_str("</Points>\n<Cells>\n");
        let topology = [
            ("connectivity", Slice::I64(&self.connectivity)),
            ("offsets", Slice::I64(&self.offsets)),
            ("types", Slice::U8(&self.types)),
        ];
        for (name, values) in topology {
            write_array(&mut out, &mut scratch, name, 1, values, encoding);
        }
        out.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
        out
    }

    /// Rough output size, so large snapshots are built without reallocating.
    fn estimated_size(&self, encoding: Encoding) -> usize {
        let values = 3 * self.points.len()
            + self.connectivity.len()
            + 2 * self.types.len()
            + self
                .point_data
                .iter()
                .chain(&self.cell_data)
                .map(|a| a.tuples() * a.components)
                .sum::<usize>();
        let bytes_per_value = match encoding {
            Encoding::Base64 => 11, // 8 bytes, times 4/3
            Encoding::Ascii => 24,
        };
        1024 + values * bytes_per_value
    }
}

fn scalar_f64(name: impl Into<String>, values: Vec<f64>) -> DataArray {
    DataArray {
        name: name.into(),
        components: 1,
        values: Values::F64(values),
    }
}

fn vector_f64(name: impl Into<String>, values: Vec<[f64; 3]>) -> DataArray {
    DataArray {
        name: name.into(),
        components: 3,
        values: Values::F64(values.into_flattened()),
    }
}

fn scalar_i32(name: impl Into<String>, values: Vec<i32>) -> DataArray {
    DataArray {
        name: name.into(),
        components: 1,
        values: Values::I32(values),
    }
}

/// Writes one `<DataArray>` element, contents included.
fn write_array(
    out: &mut String,
    scratch: &mut Vec<u8>,
    name: &str,
    components: usize,
    values: Slice,
    encoding: Encoding,
) {
    let _ = write!(
        out,
        "<DataArray type=\"{}\" Name=\"{}\"",
        values.vtk_type(),
        escape_attribute(name)
    );
    if components != 1 {
        let _ = write!(out, " NumberOfComponents=\"{components}\"");
    }
    match encoding {
        Encoding::Base64 => {
            out.push_str(" format=\"binary\">\n");
            scratch.clear();
            scratch.extend_from_slice(&[0; 8]); // byte count, filled in below
            match values {
                Slice::F64(v) => v.iter().for_each(|x| scratch.extend(x.to_le_bytes())),
                Slice::I32(v) => v.iter().for_each(|x| scratch.extend(x.to_le_bytes())),
                Slice::I64(v) => v.iter().for_each(|x| scratch.extend(x.to_le_bytes())),
                Slice::U8(v) => scratch.extend_from_slice(v),
            }
            let data_bytes = (scratch.len() - 8) as u64;
            scratch[..8].copy_from_slice(&data_bytes.to_le_bytes());
            BASE64.encode_string(&scratch[..], out);
        }
        Encoding::Ascii => {
            out.push_str(" format=\"ascii\">\n");
            // One tuple per line keeps vectors readable.
            let separate = |i: usize, out: &mut String| {
                if i > 0 {
                    let separator = if i.is_multiple_of(components) {
                        '\n'
                    } else {
                        ' '
                    };
                    out.push(separator);
                }
            };
            match values {
                Slice::F64(v) => v.iter().enumerate().for_each(|(i, &x)| {
                    separate(i, out);
                    format_f64(x, out);
                }),
                Slice::I32(v) => v.iter().enumerate().for_each(|(i, x)| {
                    separate(i, out);
                    let _ = write!(out, "{x}");
                }),
                Slice::I64(v) => v.iter().enumerate().for_each(|(i, x)| {
                    separate(i, out);
                    let _ = write!(out, "{x}");
                }),
                Slice::U8(v) => v.iter().enumerate().for_each(|(i, x)| {
                    separate(i, out);
                    let _ = write!(out, "{x}");
                }),
            }
        }
    }
    out.push_str("\n</DataArray>\n");
}

/// Escapes the characters that would end or corrupt an XML attribute value.
fn escape_attribute(text: &str) -> String {
    let mut escaped = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => escaped.push_str("&amp;"),
            '<' => escaped.push_str("&lt;"),
            '>' => escaped.push_str("&gt;"),
            '"' => escaped.push_str("&quot;"),
            '\'' => escaped.push_str("&apos;"),
            _ => escaped.push(c),
        }
    }
    escaped
}

/// Writes spheres as `Vertex` cells, one per centre, with point data `radius`,
/// `velocity` (vector) and `fragment` (Int32). ParaView shows them with the
/// "Point Gaussian" representation scaled by `radius`.
pub fn write_spheres(
    path: &Path,
    centres: &[[f64; 3]],
    radii: &[f64],
    velocities: &[[f64; 3]],
    fragment: &[i32],
    encoding: Encoding,
) -> Result<(), VtkError> {
    let mut grid = UnstructuredGrid::new();
    grid.set_points(centres.to_vec());
    for i in 0..centres.len() {
        let index = u32::try_from(i).expect("more than u32::MAX spheres");
        grid.add_cell(CellKind::Vertex, &[index]);
    }
    grid.point_data_scalar_f64("radius", radii.to_vec());
    grid.point_data_vector_f64("velocity", velocities.to_vec());
    grid.point_data_i32("fragment", fragment.to_vec());
    grid.write(path, encoding)
}

/// Writes line segments between `points` (e.g. beams between particle centres)
/// as `Line` cells, with the given named cell arrays (one value per line).
pub fn write_lines(
    path: &Path,
    points: &[[f64; 3]],
    lines: &[(u32, u32)],
    cell_scalars: &[(&str, &[f64])],
    cell_ints: &[(&str, &[i32])],
    encoding: Encoding,
) -> Result<(), VtkError> {
    let mut grid = UnstructuredGrid::new();
    grid.set_points(points.to_vec());
    for &(a, b) in lines {
        grid.add_cell(CellKind::Line, &[a, b]);
    }
    for &(name, values) in cell_scalars {
        grid.cell_data_scalar_f64(name, values.to_vec());
    }
    for &(name, values) in cell_ints {
        grid.cell_data_i32(name, values.to_vec());
    }
    grid.write(path, encoding)
}

/// A `.pvd` collection: a time series of snapshot files.
///
/// The collection is rewritten atomically on creation and after every
/// [`add`](Self::add), so an interrupted run leaves a valid series that lists
/// every snapshot written so far.
#[derive(Clone, Debug)]
pub struct PvdSeries {
    path: PathBuf,
    entries: Vec<(f64, String)>,
}

impl PvdSeries {
    /// Starts a series at `path` and writes it, empty.
    pub fn new(path: impl Into<PathBuf>) -> io::Result<Self> {
        let series = Self {
            path: path.into(),
            entries: Vec::new(),
        };
        series.write()?;
        Ok(series)
    }

    /// Continues a series at `path` with the `entries` it had (a
    /// checkpoint's record), and writes it.
    pub fn resume(path: impl Into<PathBuf>, entries: Vec<(f64, String)>) -> io::Result<Self> {
        let series = Self {
            path: path.into(),
            entries,
        };
        series.write()?;
        Ok(series)
    }

    /// The snapshots recorded: time and file.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Records a snapshot at simulation time `time`. `file` is relative to the
    /// directory of the `.pvd` (written with `/` separators, as ParaView expects
    /// on every platform); the snapshot file should already be written.
    pub fn add(&mut self, time: f64, file: impl AsRef<Path>) -> io::Result<()> {
        let file = file
            .as_ref()
            .components()
            .map(|c| c.as_os_str().to_string_lossy())
            .collect::<Vec<_>>()
            .join("/");
        self.entries.push((time, file));
        self.write()
    }

    /// Path of the `.pvd` file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Number of snapshots recorded.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no snapshot has been recorded yet.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn write(&self) -> io::Result<()> {
        let mut out = String::from(
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n\
             <Collection>\n",
        );
        for (time, file) in &self.entries {
            out.push_str("<DataSet timestep=\"");
            format_f64(*time, &mut out);
            let _ = writeln!(
                out,
                "\" group=\"\" part=\"0\" file=\"{}\"/>",
                escape_attribute(file)
            );
        }
        out.push_str("</Collection>\n</VTKFile>\n");
        write_atomic(&self.path, out.as_bytes())
    }
}
