//! numpy in and out: one state of shape (6,) or many of shape (N, 6), and the parallel loop over
//! rows that every batch uses.

use numpy::ndarray::{Array, IxDyn};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pardyn::Error;
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::errors;

/// Rows per parallel task; below two of them a batch runs on the calling thread.
const CHUNK: usize = 256;

/// An input of rows of `width` numbers: a float64 array of shape (width,) (one row) or
/// (N, width), or anything `numpy.ascontiguousarray(…, float64)` turns into one.
pub struct Rows<'py> {
    array: PyReadonlyArrayDyn<'py, f64>,
    /// Number of rows.
    pub n: usize,
    /// One row given as shape (width,).
    pub single: bool,
    width: usize,
}

impl<'py> Rows<'py> {
    /// Reads `obj` (the argument `name`) as rows of `width` numbers.
    pub fn new(obj: &Bound<'py, PyAny>, name: &str, width: usize) -> PyResult<Self> {
        let py = obj.py();
        // Row-major: `as_slice` also accepts Fortran order, whose numbers are column after column.
        let contiguous = |a: &PyReadonlyArrayDyn<'py, f64>| a.is_c_contiguous();
        let array = match obj.extract::<PyReadonlyArrayDyn<'py, f64>>() {
            Ok(a) if contiguous(&a) => a,
            _ => {
                let numpy = py.import("numpy")?;
                // numpy would drop an imaginary part with a mere warning.
                if numpy.call_method1("iscomplexobj", (obj,))?.is_truthy()? {
                    return Err(errors::input(py, format!("`{name}` is complex: give real numbers")));
                }
                let converted = numpy
                    .call_method1("ascontiguousarray", (obj, "float64"))
                    .map_err(|e| errors::input(py, format!("`{name}` is not an array of numbers: {e}")))?;
                converted.extract::<PyReadonlyArrayDyn<'py, f64>>()?
            }
        };
        let shape = array.shape().to_vec();
        let (n, single) = match shape.as_slice() {
            [w] if *w == width => (1, true),
            [n, w] if *w == width => (*n, false),
            _ => {
                return Err(errors::input(
                    py,
                    format!("`{name}` must have shape ({width},) or (N, {width}); it has shape {shape:?}"),
                ));
            }
        };
        Ok(Rows { array, n, single, width })
    }

    /// The numbers, which batch threads can read.
    pub fn slab(&self) -> Slab<'_> {
        let data = self.array.as_slice().expect("made contiguous in `new`");
        Slab { data, n: self.n, single: self.single, width: self.width }
    }
}

/// The numbers of a [`Rows`], row after row: plain data that batch threads share.
#[derive(Clone, Copy)]
pub struct Slab<'a> {
    /// The numbers.
    pub data: &'a [f64],
    /// Number of rows.
    pub n: usize,
    /// One row given as shape (width,).
    pub single: bool,
    width: usize,
}

impl Slab<'_> {
    /// Row `r`.
    pub fn row(&self, r: usize) -> &[f64] {
        &self.data[r * self.width..(r + 1) * self.width]
    }

    /// Row `r`, or the only row of a single one (an argument broadcast over a batch).
    pub fn row_or_only(&self, r: usize) -> &[f64] {
        if self.single { self.row(0) } else { self.row(r) }
    }

    /// Every row as a vector of six (for width 6).
    pub fn vectors(&self) -> Vec<nalgebra::Vector6<f64>> {
        (0..self.n).map(|r| vector6(self.row(r))).collect()
    }
}

/// The six numbers of a float64 array of shape (6,) in row-major order, copied at once; `None`
/// for any other input (which [`Rows`] then reads). This is the single call's fast path: it
/// skips the borrow bookkeeping of [`Rows`], worth a few hundred ns per argument.
pub fn single6(obj: &Bound<'_, PyAny>) -> Option<[f64; 6]> {
    let a = obj.cast::<PyArray1<f64>>().ok()?;
    if a.len() != 6 || !a.is_c_contiguous() {
        return None;
    }
    // SAFETY: the GIL is held and no Python code runs until the six numbers are copied, so
    // nothing can write to the array meanwhile.
    let s = unsafe { a.as_slice() }.ok()?;
    s.try_into().ok()
}

/// Writes `data`, the numbers of a result of shape `shape`, into the caller's array `out`
/// (float64, C order, of that shape, writable) and returns it, or returns a new array of `data`
/// made by `make`. The inputs' borrows must be released before (`out` may be an input: the
/// result is complete before it is written, as with numpy's `out=`).
pub fn into_out<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    data: Vec<f64>,
    shape: &[usize],
    make: impl FnOnce(Vec<f64>) -> Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let Some(out) = out else { return Ok(make(data)) };
    let a = out.cast::<PyArrayDyn<f64>>().map_err(|_| {
        let kind = out.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string());
        errors::input(py, format!("`out` must be a float64 numpy array of shape {shape:?}; it is a {kind}"))
    })?;
    if a.shape() != shape {
        return Err(errors::input(
            py,
            format!("`out` must have shape {shape:?}; it has shape {:?}", a.shape()),
        ));
    }
    if !a.is_c_contiguous() {
        return Err(errors::input(py, "`out` must be in C order (contiguous rows)".into()));
    }
    let mut w = a.try_readwrite().map_err(|e| errors::input(py, format!("`out` must be writable: {e}")))?;
    w.as_slice_mut()
        .map_err(|e| errors::input(py, format!("`out` must be writable: {e}")))?
        .copy_from_slice(&data);
    Ok(out.clone())
}

/// The shape of a result of `rows` rows of shape `row_shape`, as [`output`] makes it.
pub fn shape_of(rows: usize, single: bool, row_shape: &[usize]) -> Vec<usize> {
    let mut shape = Vec::with_capacity(row_shape.len() + 1);
    if !single {
        shape.push(rows);
    }
    shape.extend_from_slice(row_shape);
    shape
}

/// An integer argument `name` (default `default` when not given) of at least `min`. A negative
/// or huge Python int is an `InputError` naming the argument, not the builtin `OverflowError` of
/// a conversion to an unsigned number.
pub fn count(obj: Option<&Bound<'_, PyAny>>, name: &str, default: usize, min: usize) -> PyResult<usize> {
    let Some(obj) = obj else { return Ok(default) };
    let py = obj.py();
    let bad =
        |got: String| errors::input(py, format!("`{name}` must be an integer of at least {min}; got {got}"));
    if obj.is_instance_of::<pyo3::types::PyBool>() || !obj.is_instance_of::<pyo3::types::PyInt>() {
        let got = obj.repr().map_or_else(|_| "?".to_string(), |r| r.to_string());
        return Err(bad(got));
    }
    match obj.extract::<i64>() {
        Ok(v) if v >= min as i64 => Ok(v as usize),
        _ => Err(bad(obj.to_string())),
    }
}

/// Writes one state's six numbers into `out` (as [`into_out`]) under the GIL without the borrow
/// bookkeeping, or returns them as a new array of shape (6,): the single call's fast path.
pub fn out6<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    v: &nalgebra::Vector6<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    if let Some(a) = out.and_then(|o| o.cast::<PyArray1<f64>>().ok()) {
        // SAFETY: reads the flags of a live array object.
        let writeable = unsafe { (*a.as_array_ptr()).flags & numpy::npyffi::flags::NPY_ARRAY_WRITEABLE != 0 };
        if a.len() == 6 && a.is_c_contiguous() && writeable {
            // SAFETY: the GIL is held and no Python code runs while the six numbers are written;
            // no Rust borrow of a Python array outlives a call of this module.
            if let Ok(s) = unsafe { a.as_slice_mut() } {
                s.copy_from_slice(v.as_slice());
                return Ok(a.clone().into_any());
            }
        }
    }
    into_out(py, out, v.as_slice().to_vec(), &[6], |_| array6(py, v))
}

/// One state's six numbers out, shape (6,).
pub fn array6<'py>(py: Python<'py>, v: &nalgebra::Vector6<f64>) -> Bound<'py, PyAny> {
    PyArray1::from_slice(py, v.as_slice()).into_any()
}

/// Checks that the inputs `(name, rows)` agree in shape with the first.
pub fn same_shape(py: Python<'_>, inputs: &[(&str, Slab)]) -> PyResult<()> {
    let (first, a) = inputs[0];
    for (name, b) in &inputs[1..] {
        if b.n != a.n || b.single != a.single {
            return Err(errors::input(
                py,
                format!("`{name}` must have the shape of `{first}` ({} rows); it has {}", a.n, b.n),
            ));
        }
    }
    Ok(())
}

/// Six numbers as a vector (the caller has checked the length).
pub fn vector6(s: &[f64]) -> nalgebra::Vector6<f64> {
    nalgebra::Vector6::from_column_slice(s)
}

/// The numbers of fixed-size vectors, one after another (the data of an (N, D) array).
pub fn flat<const D: usize>(vectors: impl IntoIterator<Item = nalgebra::SVector<f64, D>>) -> Vec<f64> {
    let mut out = Vec::new();
    for v in vectors {
        out.extend_from_slice(v.as_slice());
    }
    out
}

/// Runs `f(row, out_row)` for rows 0..n, `out_row` having `width` numbers, in parallel without
/// the GIL when there are many rows. Returns the numbers row after row, or the error of the
/// lowest failing row (named in the exception unless the input was one state, `single`).
pub fn map_rows<F>(py: Python<'_>, n: usize, single: bool, width: usize, f: F) -> PyResult<Vec<f64>>
where
    F: Fn(usize, &mut [f64]) -> Result<(), Error> + Sync,
{
    let mut out = vec![0.0; n * width];
    let run_chunk = |c: usize, chunk: &mut [f64]| -> Option<(usize, Error)> {
        chunk.chunks_mut(width).enumerate().find_map(|(k, o)| {
            let r = c * CHUNK + k;
            f(r, o).err().map(|e| (r, e))
        })
    };
    let failed = if n < 2 * CHUNK || width == 0 {
        run_chunk(0, &mut out)
    } else {
        py.detach(|| {
            out.par_chunks_mut(CHUNK * width)
                .enumerate()
                .filter_map(|(c, chunk)| run_chunk(c, chunk))
                .min_by_key(|(r, _)| *r)
        })
    };
    match failed {
        // A batch names its row; one state given as (6,) has none.
        Some((r, e)) => Err(errors::to_py(py, &e, (!single).then_some(r))),
        None => Ok(out),
    }
}

/// The numbers of `rows` rows of shape `row_shape` as an array: shape `row_shape` for one row
/// given as a single state, else (rows, *row_shape).
pub fn output<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    rows: usize,
    single: bool,
    row_shape: &[usize],
) -> Bound<'py, PyArrayDyn<f64>> {
    let shape = shape_of(rows, single, row_shape);
    let array = Array::from_shape_vec(IxDyn(&shape), data).expect("the data has rows × row_shape numbers");
    PyArrayDyn::from_owned_array(py, array)
}
