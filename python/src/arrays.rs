//! The arrays a Python call is given (genomes, actions), judged by what they are, their shape and
//! their dtype before anything is copied or converted: a batch too large to hold is refused
//! before it is read, and a masked array or values that are not real numbers are refused rather
//! than read wrong.

use numpy::{PyArrayDescrMethods, PyReadonlyArray2, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors;
use neurogen::brain::Genome;

/// A masked array refused: numpy's own readers would drop its mask without a word.
pub fn refuse_masked(value: &Bound<'_, PyAny>, name: &str) -> PyResult<()> {
    let masked = value.py().import("numpy")?.getattr("ma")?.getattr("MaskedArray")?;
    if value.is_instance(&masked)? {
        return Err(errors::argument(
            name,
            format!(
                "a plain array, not a masked array (numpy.ma), whose mask would be ignored: pass \
                 `{name}.filled(value)`, or only the entries you mean"
            ),
        ));
    }
    Ok(())
}

/// `value` as a numpy array: an array as it is (no copy), anything else read by numpy once
/// `length_ok` has accepted its length (a list repeating one row costs a pointer a row, its array
/// the whole row).
fn as_array<'py>(
    value: &Bound<'py, PyAny>,
    name: &str,
    length_ok: impl Fn(usize) -> PyResult<()>,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    refuse_masked(value, name)?;
    if let Ok(array) = value.cast::<PyUntypedArray>() {
        return Ok(array.clone());
    }
    if let Ok(len) = value.len() {
        length_ok(len)?;
    }
    let refused = |why: String| {
        errors::argument(
            name,
            format!("an array of numbers: numpy cannot read {} as one ({why})", errors::repr(value)),
        )
    };
    let array =
        value.py().import("numpy")?.call_method1("asarray", (value,)).map_err(|e| refused(e.to_string()))?;
    array.cast_into::<PyUntypedArray>().map_err(|e| refused(e.to_string()))
}

/// Refuses a dtype that is not real numbers (complex, text, bytes, objects, times, booleans,
/// records), saying how to pass them.
fn refuse_unreal(array: &Bound<'_, PyUntypedArray>, name: &str) -> PyResult<()> {
    let dtype = array.dtype();
    let fix = match dtype.kind() {
        b'f' | b'i' | b'u' => return Ok(()),
        b'c' => format!("pass `{name}.real` if the imaginary parts are 0"),
        b'b' => format!("booleans are not genes; `{name}.astype(float)` if you mean 0 and 1"),
        b'U' | b'S' | b'O' => format!("convert them first, e.g. `{name}.astype(float)`"),
        _ => "pass genes as a float array".to_string(),
    };
    Err(errors::argument(name, format!("real numbers (a float or int array), not {dtype}: {fix}")))
}

/// A shape as Python writes it: `(3,)`, `(2, 18)`.
pub fn tuple(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!("({})", shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// Genomes of `size` genes: an array of shape (N, size), or (size,) for one, of real numbers,
/// whose N `rows_ok` accepts before any gene is read. Genes are float32 inside: each must be
/// finite and within float32's range.
pub fn genomes(
    value: &Bound<'_, PyAny>,
    name: &str,
    size: usize,
    rows_ok: impl Fn(usize) -> PyResult<()>,
) -> PyResult<Vec<Genome>> {
    // A list as long as one genome may be that genome; a longer one is counted as rows.
    let array = as_array(value, name, |len| if len > size { rows_ok(len) } else { Ok(()) })?;
    refuse_unreal(&array, name)?;
    let shape = array.shape().to_vec();
    let (rows, cols) = match shape[..] {
        [cols] => (1, cols),
        [rows, cols] => (rows, cols),
        _ => {
            let n = shape.len();
            return Err(errors::argument(
                name,
                format!(
                    "an array of shape (N, {size}) of real numbers, not {n} dimensions of shape {}",
                    tuple(&shape)
                ),
            ));
        }
    };
    if cols != size {
        return Err(errors::argument(
            name,
            format!("an array of shape (N, {size}) of real numbers, not shape {}", tuple(&shape)),
        ));
    }
    rows_ok(rows)?;
    genes(&array, name)
}

/// The genes of a checked (N, size) or (size,) real array, each a finite float32.
fn genes(array: &Bound<'_, PyUntypedArray>, name: &str) -> PyResult<Vec<Genome>> {
    let np = array.py().import("numpy")?;
    let array =
        np.call_method1("atleast_2d", (np.call_method1("ascontiguousarray", (array, "float64"))?,))?;
    let array: PyReadonlyArray2<'_, f64> = array.extract()?;
    let view = array.as_array();
    if let Some(((row, col), v)) =
        view.indexed_iter().find(|(_, v)| !v.is_finite() || v.abs() > f64::from(f32::MAX))
    {
        return Err(errors::argument(
            name,
            format!("genes that are finite float32 numbers (at most 3.4e38), not {v:e} at [{row}, {col}]"),
        ));
    }
    Ok(view.rows().into_iter().map(|r| Genome(r.iter().map(|g| *g as f32).collect())).collect())
}
