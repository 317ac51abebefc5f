//! One field list per class: [`frozen_class!`] makes the Python class of a `Copy` Rust struct —
//! the constructor (keyword arguments, `None` meaning the default), a getter per field,
//! `to_dict`, `replace`, `__reduce__` (pickle), `__repr__` and `==` — from a list of
//! `name: Converter => path.in.the.struct`. [`readonly_class!`] makes the getters, `to_dict`
//! and `__repr__` of a result type. The converters are in [`crate::convert`].

use crate::convert::Wrap;
use crate::errors::invalid;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// What [`frozen_class!`] generates for each class, used by the helpers below.
pub(crate) trait Frozen: Wrap {
    /// The class name.
    const CLASS: &'static str;
    /// The fields, in constructor order.
    const FIELDS: &'static [&'static str];
    /// Old names still accepted by the constructor and `replace` (deprecated), and the new ones.
    const ALIASES: &'static [(&'static str, &'static str)] = &[];
    /// The value every field not given takes.
    fn default_inner() -> Self::Inner;
    /// Sets field `key` from `v` (its default if `v` is None); false if there is no such field.
    fn set(inner: &mut Self::Inner, key: &str, v: &Bound<'_, PyAny>) -> PyResult<bool>;
    /// The pairs a given `(field, value)` stands for (itself by default): a field whose value of
    /// one kind sets other fields (`SimConfig(reference="circle")` is `scenario="circle"`).
    fn redirect<'py>(
        key: String,
        v: Bound<'py, PyAny>,
    ) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
        Ok(vec![(key, v)])
    }
    /// Checks which fields were given together, before any is set.
    fn before(_given: &dyn Fn(&str) -> bool) -> PyResult<()> {
        Ok(())
    }
    /// Runs after the given fields are set, before `check`; `given` tells which were given.
    fn after(_inner: &mut Self::Inner, _given: &dyn Fn(&str) -> bool) -> PyResult<()> {
        Ok(())
    }
    /// Validates the whole value (the error names the field and its range).
    fn check(inner: &Self::Inner) -> PyResult<()>;
    /// `(field, value as the constructor takes it)` in constructor order.
    fn args<'py>(&self, py: Python<'py>) -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>>;
}

/// The name `key` stands for (a deprecated alias warns).
fn resolve<P: Frozen>(py: Python<'_>, key: &str) -> PyResult<String> {
    match P::ALIASES.iter().find(|(old, _)| *old == key) {
        Some((old, new)) => {
            let msg = format!("{}: {old}= is deprecated, use {new}=", P::CLASS);
            let warning = py.get_type::<pyo3::exceptions::PyDeprecationWarning>();
            PyErr::warn(py, warning.as_any(), &std::ffi::CString::new(msg)?, 2)?;
            Ok((*new).to_owned())
        }
        None => Ok(key.to_owned()),
    }
}

/// `inner` with the `(key, value)` pairs set (a None value restores the default), checked;
/// `what` names the caller in the unknown-field message, `quote` quotes the key there.
pub(crate) fn apply<'py, P: Frozen>(
    mut inner: P::Inner,
    pairs: impl Iterator<Item = (Bound<'py, PyAny>, Bound<'py, PyAny>)>,
    what: &str,
    quote: bool,
) -> PyResult<P::Inner> {
    let mut named = Vec::new();
    for (k, v) in pairs {
        let name = resolve::<P>(k.py(), &k.str()?.to_string())?;
        if !P::FIELDS.contains(&name.as_str()) {
            let shown = if quote { k.repr()?.to_string() } else { name };
            let valid = P::FIELDS.join(", ");
            return Err(invalid(format!(
                "{what}: unknown field {shown}; valid: {valid}"
            )));
        }
        named.extend(P::redirect(name, v)?);
    }
    let given = |k: &str| named.iter().any(|(n, v)| n == k && !v.is_none());
    P::before(&given)?;
    for (name, v) in &named {
        P::set(&mut inner, name, v)?;
    }
    P::after(&mut inner, &given)?;
    P::check(&inner)?;
    Ok(inner)
}

/// The constructor: the default with the given fields set.
pub(crate) fn make<P: Frozen>(
    py: Python<'_>,
    args: &[(&str, Option<&Bound<'_, PyAny>>)],
) -> PyResult<P> {
    let pairs = args.iter().filter_map(|(k, v)| {
        let v = (*v)?;
        (!v.is_none()).then(|| (pyo3::types::PyString::new(py, k).into_any(), v.clone()))
    });
    apply::<P>(P::default_inner(), pairs, P::CLASS, false).map(P::wrap)
}

/// The value a dict of fields gives (`name`: the argument, for messages).
pub(crate) fn from_dict<P: Frozen>(d: &Bound<'_, PyDict>, name: &str) -> PyResult<P::Inner> {
    let pairs = d.iter().filter(|(_, v)| !v.is_none());
    apply::<P>(P::default_inner(), pairs, name, true)
}

/// `replace(**changes)`: a copy with some fields changed (None: back to the default),
/// validated again.
pub(crate) fn replace<P: Frozen>(p: &P, changes: Option<&Bound<'_, PyDict>>) -> PyResult<P> {
    let what = format!("{}.replace", P::CLASS);
    let pairs = changes.into_iter().flat_map(|d| d.iter());
    apply::<P>(p.inner(), pairs, &what, false).map(P::wrap)
}

/// A dict of `(field, value)` pairs, in order.
pub(crate) fn dict<'py, 'a>(
    py: Python<'py>,
    fields: impl IntoIterator<Item = (&'a str, Bound<'py, PyAny>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in fields {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// The value of field `name` among `(field, value)` pairs (None if it is none of them).
pub(crate) fn field<'py>(
    fields: Vec<(&str, Bound<'py, PyAny>)>,
    name: &str,
) -> Option<Bound<'py, PyAny>> {
    fields.into_iter().find(|(k, _)| *k == name).map(|(_, v)| v)
}

/// The fields as a dict, in constructor order (`cls(**d)` makes the same object).
pub(crate) fn to_dict<'py, P: Frozen>(p: &P, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    dict(py, p.args(py)?)
}

/// `(cls, args)` with the constructor's positional arguments.
pub(crate) fn reduce<'py, P: Frozen>(slf: &Bound<'py, P>) -> PyResult<Bound<'py, PyTuple>> {
    let py = slf.py();
    let args = slf.get().args(py)?.into_iter().map(|(_, v)| v);
    (slf.as_any().get_type(), PyTuple::new(py, args)?).into_pyobject(py)
}

/// `Name(field=value, ...)` from `(field, value)` pairs.
pub(crate) fn repr<'py>(name: &str, fields: Vec<(&str, Bound<'py, PyAny>)>) -> PyResult<String> {
    let parts: PyResult<Vec<String>> = fields
        .into_iter()
        .map(|(k, v)| Ok(format!("{k}={}", v.repr()?)))
        .collect();
    Ok(format!("{name}({})", parts?.join(", ")))
}

/// A frozen, comparable, picklable Python class wrapping a Rust value `inner`.
macro_rules! frozen_struct {
    ($(#[$cm:meta])* $name:ident($core:ty)) => {
        $(#[$cm])*
        #[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
        #[derive(Clone, PartialEq)]
        pub(crate) struct $name {
            pub(crate) inner: $core,
        }
    };
}

/// The `#[pymethods]` of a class whose fields depend on its variant, named by the getter
/// `$tag` (the class's `tag()`): a getter per name that looks the field up in the class's
/// `fields(py)` (None where the variant has none), `to_dict` (the tag, then the fields),
/// `__repr__` (`Class.<tag>(fields)`) and the class's other methods (`extra`).
macro_rules! variant_getters {
    (
        $name:ident, $(#[$tm:meta])* $tag:ident { $($(#[$m:meta])* $f:ident,)+ }
        extra { $($extra:tt)* }
    ) => {
        #[pymethods]
        impl $name {
            $(#[$tm])*
            #[getter]
            fn $tag(&self) -> &'static str {
                self.tag()
            }
            $($(#[$m])*
            #[getter]
            fn $f<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
                Ok($crate::class::field(self.fields(py)?, stringify!($f)))
            })+
            #[doc = concat!("`", stringify!($tag), "` and the fields, as a dict.")]
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                let tag = pyo3::types::PyString::new(py, self.tag()).into_any();
                $crate::class::dict(py, std::iter::once((stringify!($tag), tag)).chain(self.fields(py)?))
            }
            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                let name = format!(concat!(stringify!($name), ".{}"), self.tag());
                $crate::class::repr(&name, self.fields(py)?)
            }
            $($extra)*
        }
    };
}

/// The class of a `Copy` Rust value from its field list; see the module documentation.
/// `presets` names argument-free constructors of the Rust type that become static methods of the
/// same name (`Vehicle.paper()` is `CoreVehicle::paper()`); `extra` holds the class's other
/// methods (they go into the same `#[pymethods]` block).
macro_rules! frozen_class {
    (
        $(#[$cm:meta])*
        $name:ident($core:ty) = $default:expr; prefix $prefix:literal; check $check:expr;
        $(aliases [$($old:ident => $new:literal),*];)?
        $(redirect $redirect:expr;)?
        $(before $before:expr;)?
        $(after $after:expr;)?
        fields { $($(#[$fm:meta])* $f:ident : $conv:ty => $($path:ident).+,)+ }
        $(presets { $($(#[$pm:meta])* $preset:ident,)+ })?
        extra { $($extra:tt)* }
    ) => {
        frozen_struct!($(#[$cm])* $name($core));

        impl $crate::convert::Wrap for $name {
            type Inner = $core;
            fn inner(&self) -> $core {
                self.inner.clone()
            }
            fn wrap(inner: $core) -> Self {
                Self { inner }
            }
        }

        impl $crate::class::Frozen for $name {
            const CLASS: &'static str = stringify!($name);
            const FIELDS: &'static [&'static str] = &[$(stringify!($f)),+];
            $(const ALIASES: &'static [(&'static str, &'static str)] =
                &[$((stringify!($old), $new)),*];)?
            fn default_inner() -> $core {
                $default
            }
            fn set(inner: &mut $core, key: &str, v: &Bound<'_, PyAny>) -> PyResult<bool> {
                use $crate::convert::Conv;
                match key {
                    $(stringify!($f) if v.is_none() => {
                        inner.$($path).+ = Self::default_inner().$($path).+
                    })+
                    $(stringify!($f) => <$conv>::set(
                        v, concat!($prefix, stringify!($f)), &mut inner.$($path).+)?,)+
                    _ => return Ok(false),
                }
                Ok(true)
            }
            $(fn redirect<'py>(key: String, v: Bound<'py, PyAny>)
                -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
                ($redirect)(key, v)
            })?
            $(fn before(given: &dyn Fn(&str) -> bool) -> PyResult<()> {
                ($before)(given)
            })?
            $(fn after(inner: &mut $core, given: &dyn Fn(&str) -> bool) -> PyResult<()> {
                ($after)(inner, given)
            })?
            fn check(inner: &$core) -> PyResult<()> {
                ($check)(inner)
            }
            fn args<'py>(&self, py: Python<'py>)
                -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>> {
                use $crate::convert::Conv;
                Ok(vec![$((stringify!($f), <$conv>::show_arg(py, &self.inner.$($path).+)?)),+])
            }
        }

        #[pymethods]
        impl $name {
            #[new]
            #[pyo3(signature = ($($f = None),+ $($(, $old = None)*)?))]
            #[allow(clippy::too_many_arguments)]
            fn new(py: Python<'_>, $($f: Option<&Bound<'_, PyAny>>),+
                $($(, $old: Option<&Bound<'_, PyAny>>)*)?) -> PyResult<Self> {
                $crate::class::make(py, &[$((stringify!($f), $f)),+ $($(, (stringify!($old), $old))*)?])
            }
            $(
                $(#[$fm])*
                #[getter]
                fn $f<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    <$conv as $crate::convert::Conv<_>>::show(py, &self.inner.$($path).+)
                }
            )+
            /// The fields as a dict, in constructor order (`cls(**d)` makes it again).
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                $crate::class::to_dict(self, py)
            }
            /// A copy with some fields changed (validated again; None restores the default).
            #[pyo3(signature = (**changes))]
            fn replace(&self, changes: Option<&Bound<'_, pyo3::types::PyDict>>) -> PyResult<Self> {
                $crate::class::replace(self, changes)
            }
            fn __reduce__<'py>(slf: &Bound<'py, Self>)
                -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
                $crate::class::reduce(slf)
            }
            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                $crate::class::repr(stringify!($name), $crate::class::Frozen::args(self, py)?)
            }
            $($(
                $(#[$pm])*
                #[staticmethod]
                fn $preset() -> Self {
                    Self { inner: <$core>::$preset() }
                }
            )+)?
            $($extra)*
        }
    };
}

/// The getters, `to_dict` and `__repr__` of a read-only result wrapping a Rust value, from a
/// field list as in [`frozen_class!`]; also `$name::stack`, the fields of many values as one
/// array each (the fields whose converter stacks). `computed` lists getters that return the Rust
/// method of the same name, `also` getters of other names for fields (neither is part of
/// `to_dict`).
macro_rules! readonly_class {
    (
        $(#[$cm:meta])*
        $name:ident($core:ty);
        fields { $($(#[$fm:meta])* $f:ident : $conv:ty => $($path:ident).+,)+ }
        $(computed { $($(#[$gm:meta])* $g:ident: $gt:ty,)+ })?
        $(also { $($(#[$am:meta])* $a:ident : $aconv:ty => $($apath:ident).+,)+ })?
        extra { $($extra:tt)* }
    ) => {
        $(#[$cm])*
        #[pyclass(module = "quadctl._core", frozen)]
        #[derive(Clone)]
        pub(crate) struct $name {
            pub(crate) inner: $core,
        }

        impl $name {
            fn fields<'py>(&self, py: Python<'py>)
                -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>> {
                use $crate::convert::Conv;
                Ok(vec![$((stringify!($f), <$conv>::show(py, &self.inner.$($path).+)?)),+])
            }
            /// Each stackable field of `items` as one array, by name.
            #[allow(dead_code)]
            pub(crate) fn stack<'py>(py: Python<'py>, items: &[$core])
                -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                use $crate::convert::Conv;
                let d = pyo3::types::PyDict::new(py);
                $(if let Some(a) = <$conv>::stack(py, items.iter().map(|c| c.$($path).+).collect())? {
                    d.set_item(stringify!($f), a)?;
                })+
                Ok(d)
            }
        }

        #[pymethods]
        impl $name {
            $(
                $(#[$fm])*
                #[getter]
                fn $f<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    <$conv as $crate::convert::Conv<_>>::show(py, &self.inner.$($path).+)
                }
            )+
            /// Every field as a dict.
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                $crate::class::dict(py, self.fields(py)?)
            }
            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                $crate::class::repr(stringify!($name), self.fields(py)?)
            }
            $($(
                $(#[$gm])*
                #[getter]
                fn $g(&self) -> $gt {
                    self.inner.$g()
                }
            )+)?
            $($(
                $(#[$am])*
                #[getter]
                fn $a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    <$aconv as $crate::convert::Conv<_>>::show(py, &self.inner.$($apath).+)
                }
            )+)?
            $($extra)*
        }
    };
}
