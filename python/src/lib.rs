//! `stewart._stewart`: the native half of the Python package.
//!
//! Each function takes C-contiguous `float64` arrays of fixed shape (the
//! Python half, `stewart/__init__.py`, makes them so and shapes the
//! results), releases the GIL for the computation and runs it through the
//! library, in parallel where the library does. Library errors become
//! Python exceptions with the command line's message: bad input
//! (`exit_code` 2) is a `ValueError`, a file that cannot be written an
//! `OSError`, anything else a `RuntimeError`.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use numpy::{
    PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString, PyTuple};
use rayon::prelude::*;
use serde_json::Value;

use stewart::batch::{BatchIk, BatchIkSettings, Replay, INLINE_MAX};
use stewart::constraints::Failure;
use stewart::geometry::Design;
use stewart::study::runner::{run_study, NoProgress, Progress, RunOptions};
use stewart::study::{DesignSpec, Study};
use stewart::workspace::WorkspaceSettings;

/// A library error as the Python exception a caller can catch.
fn py_err(e: stewart::Error) -> PyErr {
    let msg = e.to_string();
    match e.exit_code() {
        2 => PyValueError::new_err(msg),
        _ if matches!(e, stewart::Error::Io { .. }) => PyOSError::new_err(msg),
        _ => PyRuntimeError::new_err(msg),
    }
}

fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// A Python value (dict, list, tuple, number, string, bool, None, or a
/// NumPy array or scalar through `tolist()`) as JSON; `at` names it in
/// messages (`lmin`, `base_joints[2]`). A NaN or infinite number is
/// refused, and so are a list or dict that contains itself and nesting
/// deeper than a design or study file may have
/// ([`stewart::study::source::MAX_FLOW_DEPTH`]).
fn to_json(obj: &Bound<'_, PyAny>, at: &str) -> PyResult<Value> {
    to_json_within(obj, at, &mut Vec::new())
}

/// [`to_json`] inside the containers `open` (their addresses, outermost
/// first).
fn to_json_within(obj: &Bound<'_, PyAny>, at: &str, open: &mut Vec<usize>) -> PyResult<Value> {
    let container = obj.is_instance_of::<PyDict>()
        || obj.is_instance_of::<PyList>()
        || obj.is_instance_of::<PyTuple>();
    if container {
        let shown = if at.is_empty() { "(the dict)" } else { at };
        if open.contains(&(obj.as_ptr() as usize)) {
            return Err(value_error(format!(
                "invalid value for `{shown}`: a list or dict that contains itself (allowed: numbers, strings, lists and dicts, each inside none of its own items)"
            )));
        }
        let max = stewart::study::source::MAX_FLOW_DEPTH;
        if open.len() >= max {
            return Err(value_error(format!(
                "invalid value for `{shown}`: lists or dicts nested more than {max} deep (allowed: at most {max} levels)"
            )));
        }
        open.push(obj.as_ptr() as usize);
        let v = to_json_items(obj, at, open);
        open.pop();
        return v;
    }
    to_json_items(obj, at, open)
}

/// The conversion of [`to_json_within`], one level.
fn to_json_items(obj: &Bound<'_, PyAny>, at: &str, open: &mut Vec<usize>) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.extract::<String>()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut m = serde_json::Map::new();
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("design and settings keys must be strings"))?;
            let here = if at.is_empty() {
                key.clone()
            } else {
                format!("{at}.{key}")
            };
            m.insert(key, to_json_within(&v, &here, open)?);
        }
        return Ok(Value::Object(m));
    }
    let mut items = |it: &mut dyn Iterator<Item = Bound<'_, PyAny>>| -> PyResult<Value> {
        it.enumerate()
            .map(|(i, v)| to_json_within(&v, &format!("{at}[{i}]"), open))
            .collect::<PyResult<_>>()
            .map(Value::Array)
    };
    if let Ok(l) = obj.cast::<PyList>() {
        return items(&mut l.iter());
    }
    if let Ok(t) = obj.cast::<PyTuple>() {
        return items(&mut t.iter());
    }
    if let Ok(i) = obj.extract::<i64>() {
        if !obj.is_instance_of::<PyFloat>() {
            return Ok(Value::from(i));
        }
    }
    if let Ok(x) = obj.extract::<f64>() {
        return serde_json::Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| {
                value_error(format!(
                    "invalid value for `{at}`: {} (allowed: a finite number)",
                    stewart::numbers::number(x)
                ))
            });
    }
    if obj.hasattr("tolist")? {
        return to_json_within(&obj.call_method0("tolist")?, at, open);
    }
    Err(PyTypeError::new_err(format!(
        "`{at}`: cannot use a value of type {} here (numbers, strings, lists, dicts or NumPy arrays)",
        obj.get_type().name()?
    )))
}

/// JSON as Python objects (dicts, lists, floats, ints, strings, None).
fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match n.as_i64() {
            Some(i) => i.into_pyobject(py)?.into_any(),
            None => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A hexapod design: either model, from a preset, a design file or YAML
/// text, or explicit joints.
#[pyclass(name = "Design", module = "stewart", frozen)]
struct PyDesign {
    name: String,
    design: Design,
    /// The file's datasheet inputs (`units`, `load`, `actuators`).
    inputs: stewart::statics::StaticsInputs,
    /// The design's solver of `lengths` and of `ik` without a strut
    /// diameter or condition numbers, prepared once: a call of a few poses
    /// would otherwise spend most of its time preparing it.
    ik: BatchIk,
    /// The settings of `fk` with its default options and a replay
    /// prepared with them, from which each such call starts (`None`: the
    /// design refused them, and a call says why; a mutex, as a replay is
    /// not shared between threads, held only while one is copied).
    fk: Option<(stewart::batch::ReplaySettings, std::sync::Mutex<Replay>)>,
}

/// An error without the line of a text the caller never saw (the YAML
/// made from keyword arguments).
fn without_line(e: stewart::Error) -> stewart::Error {
    match e {
        stewart::Error::Invalid {
            field,
            value,
            allowed,
            ..
        } => stewart::Error::Invalid {
            field,
            value,
            allowed,
            line: None,
        },
        stewart::Error::Parse { message, .. } => stewart::Error::Parse {
            message,
            line: None,
        },
        e => e,
    }
}

impl PyDesign {
    /// The design with its prepared solver.
    fn new(
        name: String,
        design: Design,
        inputs: stewart::statics::StaticsInputs,
    ) -> PyResult<Self> {
        let ik = BatchIk::new(&design, &BatchIkSettings::default()).map_err(py_err)?;
        let fk = stewart::tasks::fk::ReplayOptions::default()
            .plan(&design)
            .and_then(|(s, start)| {
                let replay = Replay::new(&design, &start, &s)?;
                Ok((s, std::sync::Mutex::new(replay)))
            })
            .ok();
        Ok(Self {
            name,
            design,
            inputs,
            ik,
            fk,
        })
    }

    fn from_spec_text(text: &str) -> PyResult<Self> {
        let spec = DesignSpec::from_yaml(text).map_err(py_err)?;
        let (design, inputs) = spec.build_with_inputs(Some(text)).map_err(py_err)?;
        Self::new(spec.display_name(), design, inputs)
    }

    /// From fields given as Python values: as a design file of those keys,
    /// with messages that name the key but no line.
    fn from_fields(v: Value) -> PyResult<Self> {
        let text = serde_yaml::to_string(&v).map_err(|e| value_error(e.to_string()))?;
        let spec = DesignSpec::from_yaml(&text).map_err(|e| py_err(without_line(e)))?;
        let (design, inputs) = spec
            .build_with_inputs(None)
            .map_err(|e| py_err(without_line(e)))?;
        Self::new(spec.display_name(), design, inputs)
    }
}

#[pymethods]
impl PyDesign {
    /// A built-in design: `table1`, `table2`, `table2-beta105` or `track`.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        let spec = DesignSpec::preset(name).map_err(|e| value_error(format!("preset: {e}")))?;
        let (design, inputs) = spec.build_with_inputs(None).map_err(py_err)?;
        Self::new(spec.display_name(), design, inputs)
    }

    /// A design file (`path`), read as `stewart --design` reads it.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let f = DesignSpec::load_file_with_inputs(&path).map_err(py_err)?;
        Self::new(f.name, f.design, f.inputs)
    }

    /// A design from YAML text (the design-file schema).
    #[staticmethod]
    fn from_text(text: &str) -> PyResult<Self> {
        Self::from_spec_text(text)
    }

    /// A design from a dict of design-file keys (values: numbers, lists or
    /// NumPy arrays).
    #[staticmethod]
    fn from_dict(fields: &Bound<'_, PyDict>) -> PyResult<Self> {
        Self::from_fields(to_json(fields.as_any(), "")?)
    }

    /// A design from a design file (a path) or from YAML text: a
    /// `pathlib.Path`, or a one-line string that names an existing file or
    /// ends in `.yaml`/`.yml`, is read as a file; any other string is the
    /// file's text.
    #[staticmethod]
    fn from_yaml(source: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(s) = source.cast::<PyString>() {
            let s: String = s.extract()?;
            let t = s.trim();
            // One line that names a file, ends in .yaml/.yml or is no YAML
            // mapping at all (no `key: value`) is a path.
            let one_line = !t.contains('\n');
            if one_line
                && (t.ends_with(".yaml")
                    || t.ends_with(".yml")
                    || !t.contains(':')
                    || std::path::Path::new(t).is_file())
            {
                return Self::from_file(PathBuf::from(t));
            }
            return Self::from_spec_text(&s);
        }
        match source.extract::<PathBuf>() {
            Ok(p) => Self::from_file(p),
            Err(_) => Err(PyTypeError::new_err(format!(
                "Design.from_yaml takes a path or YAML text, not {}",
                source.get_type().name()?
            ))),
        }
    }

    /// A design from explicit joints (arrays of shape (6, 3)). Model 1:
    /// `base_joints`, `platform_joints` (platform frame, origin at the tool
    /// point), `lmin`, `lmax`; model 2: `guideway_start`, `guideway_end`,
    /// `platform_joints`, strut length `l`. Optional: `psi_deg` (omitted: no
    /// joint limit), `name` and any other design-file key.
    #[staticmethod]
    #[pyo3(signature = (platform_joints, **fields))]
    fn explicit(
        platform_joints: &Bound<'_, PyAny>,
        fields: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut m = match fields {
            Some(f) => match to_json(f.as_any(), "")? {
                Value::Object(m) => m,
                _ => serde_json::Map::new(),
            },
            None => serde_json::Map::new(),
        };
        m.retain(|_, v| !v.is_null());
        m.insert(
            "platform_joints".into(),
            to_json(platform_joints, "platform_joints")?,
        );
        if !m.contains_key("model") {
            let guideway = m.contains_key("guideway_start") || m.contains_key("guideway_end");
            m.insert(
                "model".into(),
                Value::String(if guideway { "guideway" } else { "stewart" }.into()),
            );
        }
        Self::from_fields(Value::Object(m))
    }

    /// The design's name (the `name` key, the preset or the file name).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// `stewart` (model 1, variable struts) or `guideway` (model 2).
    #[getter]
    fn model(&self) -> &'static str {
        match self.design {
            Design::Stewart(_) => "stewart",
            Design::Guideway(_) => "guideway",
        }
    }

    /// The home pose `[x, y, z, roll, pitch, yaw]` (degrees).
    #[getter]
    fn home_pose(&self) -> [f64; 6] {
        self.design.home_pose().to_deg().to_array()
    }

    /// Joint coordinates, limits, home pose and joint axes as a dict (the
    /// keys of `stewart show --json`).
    fn show<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(
            py,
            &stewart::output::design_json::design_json(&self.name, &self.design),
        )
    }

    fn __repr__(&self) -> String {
        format!("Design({:?}, model={:?})", self.name, self.model())
    }
}

/// `(n, 6)` rows of a C-contiguous array.
fn rows6<'a>(a: &'a PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<&'a [[f64; 6]]> {
    if !a.is_c_contiguous() {
        return Err(value_error(format!("{what}: a C-contiguous float64 array")));
    }
    let s = a
        .as_slice()
        .map_err(|_| value_error(format!("{what}: a C-contiguous float64 array")))?;
    if a.shape()[1] != 6 {
        return Err(value_error(format!(
            "{what}: {} columns (allowed: 6)",
            a.shape()[1]
        )));
    }
    let (rows, rest) = s.as_chunks::<6>();
    debug_assert!(rest.is_empty());
    Ok(rows)
}

/// A new zeroed C-contiguous array of shape `dims`, or NumPy's
/// `MemoryError` when it cannot be allocated (`PyArray::zeros` would panic
/// instead).
fn zeros<'py, T: numpy::Element, D: numpy::ndarray::Dimension>(
    py: Python<'py>,
    dims: D,
) -> PyResult<Bound<'py, numpy::PyArray<T, D>>> {
    let mut dims = dims;
    let ndim = dims.ndim() as std::os::raw::c_int;
    // SAFETY: as in `PyArray::zeros`, which calls the same function; the
    // pointer is checked here rather than unwrapped.
    unsafe {
        let ptr = numpy::npyffi::PY_ARRAY_API.PyArray_Zeros(
            py,
            ndim,
            dims.slice_mut().as_mut_ptr() as *mut numpy::npyffi::npy_intp,
            T::get_dtype(py).into_dtype_ptr(),
            0,
        );
        Ok(Bound::from_owned_ptr_or_err(py, ptr)?.cast_into_unchecked())
    }
}

/// A new `(n, 6)` array and its rows (see [`new_rows6`]).
type NewRows6<'py> = (Bound<'py, PyArray2<f64>>, &'py mut [[f64; 6]]);

/// A new zeroed `(n, 6)` float64 array and its rows, to be filled (zeroed
/// memory costs nothing more: the pages are faulted in on the first write
/// either way); `MemoryError` when NumPy cannot allocate it.
///
/// # Safety
/// The rows are the array's own memory: the caller keeps the array alive
/// while it uses them and hands the array to Python only once it is done.
unsafe fn new_rows6<'py>(py: Python<'py>, n: usize) -> PyResult<NewRows6<'py>> {
    let arr = zeros::<f64, _>(py, numpy::ndarray::Ix2(n, 6))?;
    // SAFETY: the array is new, C-contiguous, initialised and not shared
    // yet; the caller keeps it alive (see above).
    let s = unsafe { std::slice::from_raw_parts_mut(arr.data(), n * 6) };
    Ok((arr, s.as_chunks_mut::<6>().0))
}

/// A new zeroed length-`n` array and its elements, to be filled.
///
/// # Safety
/// As for [`new_rows6`].
unsafe fn new_vec<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    n: usize,
) -> PyResult<(Bound<'py, PyArray1<T>>, &'py mut [T])> {
    let arr = zeros::<T, _>(py, numpy::ndarray::Ix1(n))?;
    // SAFETY: as for `new_rows6`.
    let s = unsafe { std::slice::from_raw_parts_mut(arr.data(), n) };
    Ok((arr, s))
}

/// Checks the angle and coordinate ranges of poses (the CLI's limits).
fn check_poses(poses: &[[f64; 6]]) -> PyResult<()> {
    let bad_pose = |p: &[f64; 6]| stewart::pose::check_pose_deg(p).is_err();
    let bad = if poses.len() <= INLINE_MAX {
        poses.iter().position(bad_pose)
    } else {
        poses.par_iter().position_first(bad_pose)
    };
    if let Some(i) = bad {
        let (name, v, allowed) = stewart::pose::check_pose_deg(&poses[i]).unwrap_err();
        return Err(value_error(format!(
            "poses row {i}: invalid value for `{name}`: {v} (allowed: {allowed})"
        )));
    }
    Ok(())
}

const CHUNK: usize = 4096;

/// Poses per span of a long `lengths` call (about 7 ms on 2 cores), of
/// `ik` (5 ms, to 100 ms with strut distances and condition numbers) and
/// rows per span of `fk` (about 2 ms with Newton–Raphson): see
/// [`in_spans`].
const LENGTHS_SPAN: usize = 1 << 20;
const IK_SPAN: usize = 1 << 16;
const FK_SPAN: usize = CHUNK;

/// Runs `work` over `0..n` in consecutive spans of at most `span` items,
/// each with the GIL released, and looks for signals between two spans:
/// Ctrl-C raises KeyboardInterrupt there (the rows done so far stay in
/// the output arrays: new ones are dropped, an `out=` array keeps them).
/// A call of one span looks for no signal and starts no thread: a short
/// call costs one release of the GIL.
fn in_spans(
    py: Python<'_>,
    n: usize,
    span: usize,
    mut work: impl FnMut(std::ops::Range<usize>) -> PyResult<()> + Send,
) -> PyResult<()> {
    let mut start = 0;
    loop {
        let end = n.min(start + span);
        py.detach(|| work(start..end))?;
        if end == n {
            return Ok(());
        }
        py.check_signals()?;
        start = end;
    }
}

/// Strut lengths (model 1) or slider parameters (model 2) of `(n, 6)`
/// poses, nothing else; into `out` (a C-contiguous `(n, 6)` float64 array)
/// when given.
#[pyfunction]
#[pyo3(signature = (design, poses, out = None))]
fn lengths<'py>(
    py: Python<'py>,
    design: &PyDesign,
    poses: PyReadonlyArray2<'py, f64>,
    out: Option<Bound<'py, PyArray2<f64>>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = rows6(&poses, "poses")?;
    let solver = &design.ik;
    let (arr, mut guard);
    let o: &mut [[f64; 6]] = match out {
        Some(a) => {
            if !a.is_c_contiguous() {
                return Err(value_error("out: a C-contiguous float64 array"));
            }
            if a.shape() != [p.len(), 6] {
                return Err(value_error(format!(
                    "out: shape {:?} (allowed: ({}, 6), the shape of poses)",
                    a.shape(),
                    p.len()
                )));
            }
            guard = a
                .try_readwrite()
                .map_err(|_| {
                    value_error(
                        "out: a read-only array or one in use by another call (allowed: a writeable C-contiguous (n, 6) float64 array)",
                    )
                })?;
            arr = a;
            guard
                .as_slice_mut()
                .map_err(|_| value_error("out: a C-contiguous float64 array"))?
                .as_chunks_mut::<6>()
                .0
        }
        None => {
            let (a, o) = unsafe { new_rows6(py, p.len())? };
            arr = a;
            o
        }
    };
    // The kernel checks the limits as it goes; the first bad row is looked
    // for only when there is one.
    let mut ok = true;
    in_spans(py, p.len(), LENGTHS_SPAN, |r| {
        ok &= solver.values_into(&p[r.clone()], &mut o[r]);
        Ok(())
    })?;
    if !ok {
        check_poses(p)?;
    }
    Ok(arr)
}

/// Batch IK with every constraint: values `(n, 6)`, reachable `(n,)`,
/// first failure codes `(n,)` and condition numbers `(n,)` (NaN unless
/// `condition`).
#[pyfunction]
#[pyo3(signature = (design, poses, strut_diameter = 0.0, condition = false))]
#[allow(clippy::type_complexity)]
fn ik<'py>(
    py: Python<'py>,
    design: &PyDesign,
    poses: PyReadonlyArray2<'py, f64>,
    strut_diameter: f64,
    condition: bool,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<u8>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let p = rows6(&poses, "poses")?;
    let settings = stewart::tasks::ik::BatchOptions {
        strut_diameter: Some(strut_diameter),
        condition,
        statics: None,
    }
    .settings()
    .map_err(py_err)?;
    let own;
    let solver = if settings == BatchIkSettings::default() {
        &design.ik
    } else {
        own = BatchIk::new(&design.design, &settings).map_err(py_err)?;
        &own
    };
    let n = p.len();
    let (values, v) = unsafe { new_rows6(py, n)? };
    let (reach, r) = unsafe { new_vec::<bool>(py, n)? };
    let (codes, c) = unsafe { new_vec::<u8>(py, n)? };
    let (conds, k) = unsafe { new_vec::<f64>(py, n)? };
    py.detach(|| check_poses(p))?;
    let fill = |p: &[[f64; 6]], v: &mut [[f64; 6]], r: &mut [bool], c: &mut [u8], k: &mut [f64]| {
        for i in 0..p.len() {
            let row = solver.row(&p[i]);
            v[i] = row.values;
            r[i] = row.reachable();
            c[i] = row.first_failure as u8;
            k[i] = row.condition;
        }
    };
    in_spans(py, n, IK_SPAN, |s| {
        let (p, v, r, c, k) = (
            &p[s.clone()],
            &mut v[s.clone()],
            &mut r[s.clone()],
            &mut c[s.clone()],
            &mut k[s],
        );
        if p.len() <= INLINE_MAX {
            fill(p, v, r, c, k);
            return Ok(());
        }
        v.par_chunks_mut(CHUNK)
            .zip(r.par_chunks_mut(CHUNK))
            .zip(c.par_chunks_mut(CHUNK))
            .zip(k.par_chunks_mut(CHUNK))
            .zip(p.par_chunks(CHUNK))
            .for_each(|((((v, r), c), k), p)| fill(p, v, r, c, k));
        Ok(())
    })?;
    Ok((values, reach, codes, conds))
}

/// FK of `(n, 6)` lengths (model 2: slider parameters), each row started
/// from the previous solution (the first from `guess` or home): poses
/// `(n, 6)`, converged, iterations, max length error.
#[pyfunction]
#[pyo3(signature = (design, lengths, guess = None, formulation = None, method = "nr", tol = None, max_iter = None))]
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
fn fk<'py>(
    py: Python<'py>,
    design: &PyDesign,
    lengths: PyReadonlyArray2<'py, f64>,
    guess: Option<[f64; 6]>,
    formulation: Option<&str>,
    method: &str,
    tol: Option<f64>,
    max_iter: Option<&Bound<'py, PyAny>>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<u32>>,
    Bound<'py, PyArray1<f64>>,
)> {
    // Any integer (a huge one too) is checked against the request's range
    // by the request layer's own message, not refused by the conversion.
    let max_iter = max_iter
        .map(|v| {
            v.extract::<i64>().map_err(|_| {
                py_err(stewart::Error::invalid(
                    "max_iter",
                    v.str().map(|s| s.to_string()).unwrap_or_default(),
                    format!("1 to {}", stewart::tasks::fk::MAX_ITER_MAX),
                ))
            })
        })
        .transpose()?;
    let d = &design.design;
    let rows = rows6(&lengths, "lengths")?;
    let request = stewart::tasks::fk::ReplayOptions {
        fk: stewart::tasks::fk::FkOptions {
            formulation: formulation.map(String::from),
            method: Some(method.to_string()),
            guess_deg: guess,
            tol,
            max_iter,
        },
        ..Default::default()
    };
    let (s, start) = request.plan(d).map_err(py_err)?;
    let n = rows.len();
    let (poses, po) = unsafe { new_rows6(py, n)? };
    let (conv, co) = unsafe { new_vec::<bool>(py, n)? };
    let (iters, it) = unsafe { new_vec::<u32>(py, n)? };
    let (errs, er) = unsafe { new_vec::<f64>(py, n)? };
    let mut replay = py.detach(|| -> PyResult<Replay> {
        for (i, r) in rows.iter().enumerate() {
            stewart::batch::check_row(d, r)
                .map_err(|m| value_error(format!("lengths row {i}: {m}")))?;
        }
        match &design.fk {
            Some((prepared, replay)) if *prepared == s => replay
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .restarted(&start),
            _ => Replay::new(d, &start, &s),
        }
        .map_err(py_err)
    })?;
    // Buffers of one span, no larger than the call (a small call allocates
    // little).
    let mut out = Vec::with_capacity(n.min(FK_SPAN));
    let mut opt = Vec::with_capacity(n.min(FK_SPAN));
    in_spans(py, n, FK_SPAN, |span| {
        opt.clear();
        opt.extend(rows[span.clone()].iter().copied().map(Some));
        out.clear();
        replay.push(&opt, &mut out, &|_, _| {}).map_err(py_err)?;
        for (r, i) in out.iter().zip(span) {
            let r = r.expect("every row is present");
            po[i] = r.pose_deg;
            co[i] = r.converged;
            it[i] = r.iterations as u32;
            er[i] = r.max_length_error;
        }
        Ok(())
    })?;
    Ok((poses, conv, iters, errs))
}

/// Every real assembly mode of one set of lengths (model 2: slider
/// parameters), nearest to `reference` (default home) first: a dict.
#[pyfunction]
#[pyo3(signature = (design, lengths, reference = None, method = "lengths"))]
fn fk_all<'py>(
    py: Python<'py>,
    design: &PyDesign,
    lengths: [f64; 6],
    reference: Option<[f64; 6]>,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let d = &design.design;
    let request = stewart::tasks::fk_all::AllModesRequest {
        method: Some(method.to_string()),
        reference_deg: reference,
    };
    let all = py
        .detach(|| request.solve(d, &lengths, "lengths"))
        .map_err(py_err)?;
    let sols = &all.modes;
    let m = sols.len();
    let (poses, po) = unsafe { new_rows6(py, m)? };
    let (cond, co) = unsafe { new_vec::<f64>(py, m)? };
    let (dist, di) = unsafe { new_vec::<f64>(py, m)? };
    let (errs, er) = unsafe { new_vec::<f64>(py, m)? };
    let (sing, si) = unsafe { new_vec::<bool>(py, m)? };
    for (i, s) in sols.iter().enumerate() {
        po[i] = s.pose.to_deg().to_array();
        co[i] = s.condition;
        di[i] = s.distance;
        er[i] = s.max_length_error;
        si[i] = s.singular;
    }
    let out = PyDict::new(py);
    out.set_item("poses", poses)?;
    out.set_item("condition", cond)?;
    out.set_item("distance", dist)?;
    out.set_item("max_length_error", errs)?;
    out.set_item("singular", sing)?;
    out.set_item("real", all.counts.real)?;
    out.set_item("finite", all.counts.finite)?;
    out.set_item("paths", all.counts.paths)?;
    out.set_item("at_infinity", all.counts.at_infinity)?;
    out.set_item("failed", all.counts.failed)?;
    out.set_item("generic_count", all.counts.generic_count)?;
    out.set_item("design_count", all.counts.design_count)?;
    out.set_item("layout", &all.layout)?;
    out.set_item("deficient", all.counts.deficient)?;
    out.set_item("degenerate", all.counts.degenerate)?;
    out.set_item("complete", all.counts.complete)?;
    out.set_item("complete_reason", all.counts.complete_reason.clone())?;
    out.set_item("notes", all.counts.notes.clone())?;
    Ok(out)
}

/// Workspace settings from a dict of the study file's `workspace:` keys.
fn workspace_settings(fields: Option<&Bound<'_, PyDict>>) -> PyResult<WorkspaceSettings> {
    let v = match fields {
        Some(f) => to_json(f.as_any(), "")?,
        None => Value::Object(Default::default()),
    };
    // Key by key first, so that a message names the setting and its value.
    if let Value::Object(m) = &v {
        for (k, x) in m {
            let one = Value::Object([(k.clone(), x.clone())].into_iter().collect());
            if let Err(e) = serde_json::from_value::<WorkspaceSettings>(one) {
                let e = e.to_string();
                return Err(value_error(if e.starts_with("unknown field") {
                    format!(
                        "unknown workspace setting `{k}` (allowed: the keys of a study's `workspace:` section: {})",
                        WorkspaceSettings::KEYS.join(", ")
                    )
                } else {
                    format!("invalid value for `{k}`: {x} ({e})")
                }));
            }
        }
    }
    let s: WorkspaceSettings =
        serde_json::from_value(v).map_err(|e| value_error(format!("workspace settings: {e}")))?;
    s.validate().map_err(py_err)?;
    Ok(s)
}

/// The workspace: a dict of per-level volumes (and certified bounds with
/// `certify`), and with `points` a dict of per-node arrays.
#[pyfunction]
#[pyo3(signature = (design, points = false, settings = None))]
fn workspace<'py>(
    py: Python<'py>,
    design: &PyDesign,
    points: bool,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = workspace_settings(settings)?;
    // `statics=True`: the design's datasheet figures per level.
    let statics = match s.statics {
        false => None,
        true => {
            let inputs = design.inputs;
            if !inputs.has_any() {
                return Err(value_error(
                    "invalid value for `statics`: true (allowed: false for a design without a load or actuators section; see docs/design-files.md)",
                ));
            }
            if let Some(name) = &s.color_by {
                return Err(value_error(format!(
                    "invalid value for `color_by`: {name} (allowed: unset; the coloured section is a picture: stewart workspace --color-by, or a workspace study)"
                )));
            }
            Some(stewart::tasks::workspace::WorkspaceStatics {
                inputs,
                twist: s.statics_twist.map(|t| t.tool_twist()),
                color_by: None,
            })
        }
    };
    let t0 = std::time::Instant::now();
    let stop = AtomicBool::new(false);
    let request = stewart::tasks::workspace::WorkspaceRequest {
        design: &design.design,
        name: &design.name,
        settings: s,
        outputs: stewart::tasks::workspace::WorkspaceOutputs {
            keep_slabs: points,
            ..Default::default()
        },
        statics,
    };
    let answer = interruptible(py, &stop, || request.run(&Stop(&stop)))?.map_err(py_err)?;
    let (summary, slabs) = (answer.summary, answer.slabs);
    let seconds = t0.elapsed().as_secs_f64();
    let out = PyDict::new(py);
    out.set_item("theta_deg", PyArray1::from_slice(py, &summary.rings_deg))?;
    out.set_item("volume", PyArray1::from_slice(py, &summary.volumes))?;
    out.set_item(
        "points_per_level",
        PyArray1::from_slice(py, &summary.counts),
    )?;
    out.set_item("volume_top", summary.volume)?;
    out.set_item("grid_points", summary.grid_points)?;
    out.set_item("grid_step", summary.grid.step)?;
    out.set_item("face_points", summary.face_points)?;
    out.set_item("lowest_point", summary.lowest_point)?;
    out.set_item("condition", summary.condition)?;
    let fails = PyDict::new(py);
    for f in Failure::ALL {
        fails.set_item(f.name(), summary.failure_counts[f as usize])?;
    }
    out.set_item("failure_counts", fails)?;
    out.set_item("seconds", seconds)?;
    if let Some(l) = &answer.statics {
        // Per level, the worst of each figure (NaN: no point at that level).
        for (i, f) in l.figures.iter().enumerate() {
            let v: Vec<f64> = l.worst.iter().map(|w| w[i].unwrap_or(f64::NAN)).collect();
            out.set_item(
                stewart::workspace::statics_levels::level_column(*f),
                PyArray1::from_vec(py, v),
            )?;
        }
    }
    if let Some(c) = &summary.certificate {
        let inner: Vec<f64> = c.levels.iter().map(|l| l.volume_inner).collect();
        let outer: Vec<f64> = c.levels.iter().map(|l| l.volume_outer).collect();
        let gap: Vec<f64> = c.levels.iter().map(|l| l.gap).collect();
        out.set_item("volume_inner", PyArray1::from_vec(py, inner))?;
        out.set_item("volume_outer", PyArray1::from_vec(py, outer))?;
        out.set_item("gap", PyArray1::from_vec(py, gap))?;
        out.set_item("gap_reached", c.gap_reached)?;
        out.set_item("certify_stopped", c.stopped.clone())?;
        out.set_item("certify_budget_reached", c.budget_reached)?;
        out.set_item("certify_boxes_classified", c.boxes_classified)?;
        out.set_item("certify_boxes", c.boxes)?;
    }
    if points {
        let g = summary.grid;
        let n: usize = slabs.iter().map(|s| s.levels.len()).sum();
        let with_cond = slabs.iter().any(|s| !s.condition.is_empty());
        let (xa, x) = unsafe { new_vec::<f64>(py, n)? };
        let (ya, y) = unsafe { new_vec::<f64>(py, n)? };
        let (za, z) = unsafe { new_vec::<f64>(py, n)? };
        let (la, l) = unsafe { new_vec::<i8>(py, n)? };
        let (fa, f) = unsafe { new_vec::<u8>(py, n)? };
        let (ca, c) = unsafe { new_vec::<f32>(py, if with_cond { n } else { 0 })? };
        let mut i = 0;
        for s in &slabs {
            for (idx, p) in g.slab_positions(s.ix).enumerate() {
                [x[i], y[i], z[i]] = p;
                l[i] = s.levels[idx];
                f[i] = s.failures[idx];
                if with_cond {
                    c[i] = s.condition.get(idx).copied().unwrap_or(f32::NAN);
                }
                i += 1;
            }
        }
        let p = PyDict::new(py);
        p.set_item("x", xa)?;
        p.set_item("y", ya)?;
        p.set_item("z", za)?;
        p.set_item("level", la)?;
        p.set_item("failure", fa)?;
        if with_cond {
            p.set_item("condition", ca)?;
        }
        out.set_item("points", p)?;
    }
    Ok(out)
}

/// Runs `work` on its own thread while this one, the GIL released between
/// looks, checks for signals every 50 ms: Ctrl-C sets `stop` (which `work`
/// watches), waits for `work` to wind down and raises KeyboardInterrupt.
fn interruptible<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|scope| {
        let handle = scope.spawn(work);
        loop {
            let finished = py.detach(|| {
                let t0 = std::time::Instant::now();
                while !handle.is_finished() && t0.elapsed() < std::time::Duration::from_millis(50) {
                    std::thread::sleep(std::time::Duration::from_millis(1));
                }
                handle.is_finished()
            });
            if finished {
                break;
            }
            if let Err(e) = py.check_signals() {
                stop.store(true, Ordering::Relaxed);
                let _ = py.detach(|| handle.join());
                return Err(e);
            }
        }
        handle
            .join()
            .map_err(|_| PyRuntimeError::new_err("internal error: the computation panicked"))
    })
}

/// A workspace observer that stops the run when `stop` is set.
struct Stop<'a>(&'a AtomicBool);

impl stewart::tasks::workspace::WorkspaceObserver for Stop<'_> {
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// A study observer that also stops the run when `stop` is set.
struct Stoppable<'a> {
    inner: &'a dyn Progress,
    stop: &'a AtomicBool,
}

impl Progress for Stoppable<'_> {
    fn start(&self, unit: &str, work: &str, total: u64, done: u64) {
        self.inner.start(unit, work, total, done)
    }
    fn work(&self, n: u64) {
        self.inner.work(n)
    }
    fn unit_done(&self) {
        self.inner.unit_done()
    }
    fn note(&self, message: &str) {
        self.inner.note(message)
    }
    fn work_total(&self, total: u64, done: u64) {
        self.inner.work_total(total, done)
    }
    fn status(&self, message: &str) {
        self.inner.status(message)
    }
    fn finish(&self) {
        self.inner.finish()
    }
    fn cancelled(&self) -> bool {
        self.stop.load(Ordering::Relaxed) || self.inner.cancelled()
    }
}

/// Writes the report page of a results directory (`stewart report`): the
/// page's path.
#[pyfunction]
#[pyo3(signature = (dir, out = None))]
fn report(py: Python<'_>, dir: PathBuf, out: Option<PathBuf>) -> PyResult<PathBuf> {
    py.detach(|| stewart::report::write_report(&dir, out.as_deref()))
        .map(|(path, _)| path)
        .map_err(py_err)
}

/// Runs (or resumes) a study file: the output directory and the run's
/// report as a dict.
#[pyfunction]
#[pyo3(signature = (path, out = None, threads = None, progress = true))]
fn run_study_file<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    threads: Option<i64>,
    progress: bool,
) -> PyResult<(PathBuf, Bound<'py, PyDict>)> {
    if let Some(t) = threads {
        if !(1..=4096).contains(&t) {
            return Err(value_error(format!(
                "invalid value for `threads`: {t} (allowed: 1 to 4096)"
            )));
        }
    }
    let study = Study::load_file(&path).map_err(py_err)?;
    let opts = RunOptions {
        out,
        shard: None,
        threads: threads.map(|t| t as usize),
        base_dir: path.parent().map(PathBuf::from).unwrap_or_default(),
    };
    let observer: Box<dyn Progress> = if progress {
        Box::new(stewart::study::progress::LogProgress::default())
    } else {
        Box::new(NoProgress)
    };
    let stop = AtomicBool::new(false);
    let watched = Stoppable {
        inner: observer.as_ref(),
        stop: &stop,
    };
    let report =
        interruptible(py, &stop, || run_study(&study, &opts, &watched))?.map_err(py_err)?;
    let d = PyDict::new(py);
    d.set_item("dir", &report.dir)?;
    d.set_item("kind", report.kind)?;
    d.set_item("unit", report.unit_label)?;
    d.set_item("units", report.units)?;
    d.set_item("skipped", report.skipped)?;
    d.set_item("evaluated", report.evaluated)?;
    d.set_item("failed", report.failed)?;
    d.set_item("rows", report.rows)?;
    d.set_item("elapsed_s", report.elapsed_s)?;
    d.set_item("files", report.files.clone())?;
    d.set_item("notes", report.notes.clone())?;
    d.set_item("summary", report.summary.clone())?;
    Ok((report.dir, d))
}

/// The names of the first-failure codes, in code order (0: `none`).
fn failure_names() -> Vec<&'static str> {
    Failure::ALL.iter().map(|f| f.name()).collect()
}

/// The datasheet figures of (n, 6) poses: a dict of (n,) float64 arrays
/// named as the columns of `stewart ik --statics` (NaN where a figure has
/// no value), and `reachable`.
#[pyfunction]
#[pyo3(signature = (design, poses, speed_mm_s=None, rate_deg_s=None))]
fn statics<'py>(
    py: Python<'py>,
    design: &PyDesign,
    poses: PyReadonlyArray2<'py, f64>,
    speed_mm_s: Option<f64>,
    rate_deg_s: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = rows6(&poses, "poses")?;
    let options = stewart::tasks::statics::StaticsOptions {
        speed_mm_s,
        rate_deg_s,
    };
    let table = stewart::tasks::statics::table(design.inputs, &options).map_err(py_err)?;
    let names = table.columns();
    let n = p.len();
    // The output arrays first (NumPy's MemoryError when they do not fit),
    // then the figures a chunk of poses at a time.
    let mut arrays = Vec::with_capacity(names.len());
    let mut columns = Vec::with_capacity(names.len());
    for _ in &names {
        let (a, c) = unsafe { new_vec::<f64>(py, n)? };
        arrays.push(a);
        columns.push(c);
    }
    let (reachable, r) = unsafe { new_vec::<bool>(py, n)? };
    py.detach(|| -> PyResult<()> {
        check_poses(p)?;
        let mut figures = Vec::new();
        let mut row = Vec::with_capacity(names.len());
        for (k, chunk) in p.chunks(16 * CHUNK).enumerate() {
            table.many(&design.design, chunk, &mut figures);
            for (j, f) in figures.iter().enumerate() {
                table.row(f, &mut row);
                for (c, v) in columns.iter_mut().zip(&row) {
                    c[k * 16 * CHUNK + j] = v.unwrap_or(f64::NAN);
                }
            }
        }
        // Every constraint, as `ik` and `ik --poses` check them.
        let check = &design.ik;
        r.par_iter_mut()
            .zip(p.par_iter())
            .for_each(|(r, q)| *r = check.row(q).reachable());
        Ok(())
    })?;
    let out = PyDict::new(py);
    for (name, a) in names.iter().zip(arrays) {
        out.set_item(name, a)?;
    }
    out.set_item("reachable", reachable)?;
    Ok(out)
}

#[pymodule]
fn _stewart(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDesign>()?;
    m.add_function(wrap_pyfunction!(lengths, m)?)?;
    m.add_function(wrap_pyfunction!(ik, m)?)?;
    m.add_function(wrap_pyfunction!(statics, m)?)?;
    m.add_function(wrap_pyfunction!(fk, m)?)?;
    m.add_function(wrap_pyfunction!(fk_all, m)?)?;
    m.add_function(wrap_pyfunction!(workspace, m)?)?;
    m.add_function(wrap_pyfunction!(run_study_file, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add("FAILURE_NAMES", PyTuple::new(m.py(), failure_names())?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
