//! NumPy ↔ nalgebra conversions with argument-named errors.

use crate::errors::{config_err, type_err};
use nalgebra::{SMatrix, SVector};
use numpy::ndarray::{Array1, Array2};
use numpy::{
    AllowTypeChange, PyArray1, PyArrayLike1, PyArrayLikeDyn, PyArrayMethods, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

/// Reads a 1-D float vector of length `D` from any array-like (NumPy array of any float or int
/// dtype, list, tuple), strided or not. Wrong length or dimension and non-finite values are a
/// `ConfigError` (a `ValueError`) naming `name`; a non-numeric object is a `TypeError`.
pub(crate) fn vector<const D: usize>(
    name: &str,
    obj: &Bound<'_, PyAny>,
) -> PyResult<SVector<f64, D>> {
    let out = if let Ok(array) = obj.cast::<PyArray1<f64>>() {
        collect::<D>(
            name,
            array.readonly().as_array().iter().copied(),
            array.len(),
        )?
    } else if let Ok(array) = obj.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
        collect::<D>(name, array.as_array().iter().copied(), array.len())?
    } else if let Ok(array) = obj.extract::<PyArrayLikeDyn<'_, f64, AllowTypeChange>>() {
        return Err(config_err(
            name,
            format!(
                "`{name}` must be 1-D of length {D}, got shape {:?}",
                array.shape()
            ),
        ));
    } else {
        let found = obj
            .get_type()
            .name()
            .map_or_else(|_| "?".to_owned(), |n| n.to_string());
        return Err(type_err(name, "a 1-D array of floats", &found));
    };
    if let Some(bad) = out.iter().find(|x| !x.is_finite()) {
        return Err(config_err(
            name,
            format!("`{name}` contains a non-finite value ({bad})"),
        ));
    }
    Ok(out)
}

fn collect<const D: usize>(
    name: &str,
    values: impl Iterator<Item = f64>,
    len: usize,
) -> PyResult<SVector<f64, D>> {
    if len != D {
        return Err(config_err(
            name,
            format!("`{name}` must have length {D}, got {len}"),
        ));
    }
    Ok(SVector::<f64, D>::from_iterator(values))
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

pub(crate) fn to_array1<const D: usize>(v: &SVector<f64, D>) -> Array1<f64> {
    Array1::from_iter(v.iter().copied())
}

pub(crate) fn to_array2<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Array2<f64> {
    Array2::from_shape_fn((R, C), |(i, j)| m[(i, j)])
}
