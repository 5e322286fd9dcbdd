//! NumPy ↔ nalgebra conversions with argument-named errors.

use crate::errors::{config_err, type_err};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1};
use numpy::ndarray::Array2;
use numpy::{
    AllowTypeChange, PyArray1, PyArrayLike1, PyArrayLikeDyn, PyArrayMethods, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

/// Reads a 1-D float vector of length `len` (fixed or chosen at run time) from any array-like
/// (NumPy array of any float or int dtype, list, tuple), strided or not. Wrong length or
/// dimension and non-finite values are a `ConfigError` (a `ValueError`) naming `name`; a
/// non-numeric object is a `TypeError`.
pub(crate) fn vector_of<K: Dim>(
    name: &str,
    obj: &Bound<'_, PyAny>,
    len: K,
) -> PyResult<OVector<f64, K>>
where
    DefaultAllocator: Allocator<K>,
{
    let n = len.value();
    let out = if let Ok(array) = obj.cast::<PyArray1<f64>>() {
        // Element by element: no copy of the array and no borrow to register (`readonly`
        // costs more than the read itself for a short vector). The length is checked first,
        // so every index is in range.
        collect(
            name,
            len,
            (0..n).map(|i| array.get_owned(i).unwrap_or(f64::NAN)),
            array.len(),
        )?
    } else if let Ok(array) = obj.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
        collect(name, len, array.as_array().iter().copied(), array.len())?
    } else if let Ok(array) = obj.extract::<PyArrayLikeDyn<'_, f64, AllowTypeChange>>() {
        return Err(config_err(
            name,
            format!(
                "`{name}` must be 1-D of length {n}, got shape {:?}",
                array.shape()
            ),
        ));
    } else {
        return Err(type_err(name, "a 1-D array of floats", obj));
    };
    if let Some(bad) = out.iter().find(|x| !x.is_finite()) {
        return Err(config_err(
            name,
            format!("`{name}` contains a non-finite value ({bad})"),
        ));
    }
    Ok(out)
}

fn collect<K: Dim>(
    name: &str,
    expected: K,
    values: impl Iterator<Item = f64>,
    len: usize,
) -> PyResult<OVector<f64, K>>
where
    DefaultAllocator: Allocator<K>,
{
    if len != expected.value() {
        return Err(config_err(
            name,
            format!("`{name}` must have length {}, got {len}", expected.value()),
        ));
    }
    Ok(OVector::<f64, K>::from_iterator_generic(
        expected, U1, values,
    ))
}

/// Reads the rows of a 2-D array-like of shape `(rows, C)` (any float or int dtype, nested
/// lists), each a length-`C` vector (`C = columns`, fixed or chosen at run time); a wrong shape
/// is a `ConfigError` naming `name`.
pub(crate) fn rows<K: Dim>(
    name: &str,
    obj: &Bound<'_, PyAny>,
    columns: K,
) -> PyResult<Vec<OVector<f64, K>>>
where
    DefaultAllocator: Allocator<K>,
{
    let c = columns.value();
    let array = obj
        .extract::<PyArrayLikeDyn<'_, f64, AllowTypeChange>>()
        .map_err(|_| type_err(name, "a 2-D array of floats", obj))?;
    let view = array.as_array();
    let shape = view.shape().to_vec();
    let matrix = view
        .into_dimensionality::<numpy::ndarray::Ix2>()
        .ok()
        .filter(|m| m.ncols() == c)
        .ok_or_else(|| {
            config_err(
                name,
                format!("`{name}` must have shape (steps, {c}), got {shape:?}"),
            )
        })?;
    // Finiteness is the core's to check (`snakepf::rollout`, before the first step).
    Ok(matrix
        .rows()
        .into_iter()
        .map(|row| OVector::<f64, K>::from_iterator_generic(columns, U1, row.iter().copied()))
        .collect())
}

/// A count argument (`n_links`, `threads`): a Python or NumPy integer `>= 0`. A negative or
/// huge integer is a `ConfigError` naming `name`; `None`, a float or a string a `TypeError`.
pub(crate) fn count(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    if obj.is_instance_of::<pyo3::types::PyBool>()
        || obj.is_instance_of::<pyo3::types::PyFloat>()
        || !obj.hasattr("__index__")?
    {
        return Err(type_err(name, "an integer", obj));
    }
    let value: i128 = obj.call_method0("__index__")?.extract().map_err(|_| {
        config_err(
            name,
            format!("`{name}` is an integer too large to represent"),
        )
    })?;
    usize::try_from(value)
        .map_err(|_| config_err(name, format!("`{name}` must be >= 0, got {value}")))
}

/// `n_links` as an argument: a Python or NumPy integer; a negative or huge one is a
/// `ConfigError` naming `robot.n_links` (not an `OverflowError`), `None` or a float a `TypeError`.
pub(crate) struct LinkCount(pub(crate) usize);

impl<'a, 'py> FromPyObject<'a, 'py> for LinkCount {
    type Error = PyErr;
    fn extract(obj: pyo3::Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        count("robot.n_links", &obj).map(Self)
    }
}

/// A finite scalar argument.
pub(crate) fn finite(name: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(config_err(
            name,
            format!("`{name}` must be finite, got {value}"),
        ))
    }
}

/// A result of the model that must be finite (every public function returns finite numbers or
/// raises): a `NumericalError` naming `quantity` otherwise (finite but extreme input overflowed).
pub(crate) fn finite_result<'a>(quantity: &str, values: &'a [f64]) -> PyResult<&'a [f64]> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(values)
    } else {
        Err(crate::errors::numerical_err(quantity))
    }
}

/// A vector result as a NumPy array, checked finite.
pub(crate) fn to_array1<'py, K: Dim>(
    py: Python<'py>,
    quantity: &str,
    v: &OVector<f64, K>,
) -> PyResult<Bound<'py, PyArray1<f64>>>
where
    DefaultAllocator: Allocator<K>,
{
    Ok(PyArray1::from_slice(
        py,
        finite_result(quantity, v.as_slice())?,
    ))
}

/// A matrix result as a NumPy array, checked finite.
pub(crate) fn to_array2<R: Dim, C: Dim>(
    quantity: &str,
    m: &OMatrix<f64, R, C>,
) -> PyResult<Array2<f64>>
where
    DefaultAllocator: Allocator<R, C>,
{
    finite_result(quantity, m.as_slice())?;
    Ok(Array2::from_shape_fn(m.shape(), |(i, j)| m[(i, j)]))
}
