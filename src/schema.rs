//! One schema per output: each command's result is a type that derives
//! `Serialize` (its `--json`, a sweep row's values) and [`Columns`] (a sweep's
//! CSV columns: the dotted path of every leaf of that JSON, nested objects as
//! `a.b`, lists as one column), from the same field declarations. A field is
//! named once, in its struct.
//!
//! ```
//! use epiflex::schema::Columns;
//! use epiflex::stability::Threshold;
//! let c = Threshold::column_names();
//! assert_eq!(&c[..3], ["eps_c", "mu_c", "mu_c_from_strain"]);
//! ```

pub use epiflex_derive::Columns;

/// The dotted paths of the leaves of a type's JSON (`#[derive(Columns)]`).
pub trait Columns {
    /// Appends the paths under `prefix` ("" at the top) to `out`.
    fn columns(prefix: &str, out: &mut Vec<String>);

    /// The paths from the top.
    fn column_names() -> Vec<String> {
        let mut out = Vec::new();
        Self::columns("", &mut out);
        out
    }
}

/// `prefix.key`, or `key` at the top.
pub fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// Types whose JSON is one value: one column.
macro_rules! leaves {
    ($($t:ty),* $(,)?) => {
        $(impl Columns for $t {
            fn columns(prefix: &str, out: &mut Vec<String>) {
                out.push(prefix.to_string());
            }
        })*
    };
}

leaves!(f64, usize, u64, i64, bool, String, &'static str);

/// A list is one column (its JSON text).
impl<T> Columns for Vec<T> {
    fn columns(prefix: &str, out: &mut Vec<String>) {
        out.push(prefix.to_string());
    }
}

/// A pair is one column (a JSON list).
impl<A, B> Columns for (A, B) {
    fn columns(prefix: &str, out: &mut Vec<String>) {
        out.push(prefix.to_string());
    }
}

/// A fixed array is one column (a JSON list).
impl<T, const N: usize> Columns for [T; N] {
    fn columns(prefix: &str, out: &mut Vec<String>) {
        out.push(prefix.to_string());
    }
}

/// An optional value has the columns of the value (empty where it is absent).
impl<T: Columns> Columns for Option<T> {
    fn columns(prefix: &str, out: &mut Vec<String>) {
        T::columns(prefix, out);
    }
}

/// A JSON value of no fixed shape is one column.
impl Columns for serde_json::Value {
    fn columns(prefix: &str, out: &mut Vec<String>) {
        out.push(prefix.to_string());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    #[derive(Serialize, Columns)]
    struct Inner {
        a: f64,
        #[serde(rename = "b_renamed")]
        b: Vec<f64>,
    }

    #[derive(Serialize, Columns)]
    struct Extra {
        note: Option<&'static str>,
    }

    #[derive(Serialize, Columns)]
    #[serde(rename_all = "lowercase")]
    enum Kind {
        One,
    }

    #[derive(Serialize, Columns)]
    struct Outer {
        x: usize,
        #[serde(flatten)]
        extra: Extra,
        inner: Option<Inner>,
        kind: Kind,
        #[serde(skip)]
        hidden: f64,
        #[columns(skip)]
        params: f64,
    }

    /// The leaves of a JSON value's objects, in serde's order of the struct
    /// (serde_json sorts its maps, so the order is compared as sets).
    fn leaves(v: &serde_json::Value, prefix: &str, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    leaves(x, &join(prefix, k), out)
                }
            }
            _ => out.push(prefix.to_string()),
        }
    }

    #[test]
    fn the_columns_are_the_leaves_of_the_json_flattened_renamed_and_skipped() {
        assert_eq!(
            Outer::column_names(),
            ["x", "note", "inner.a", "inner.b_renamed", "kind"]
        );
        let o = Outer {
            x: 1,
            extra: Extra { note: Some("n") },
            inner: Some(Inner {
                a: 1.0,
                b: vec![2.0],
            }),
            kind: Kind::One,
            hidden: 0.0,
            params: 0.0,
        };
        let mut from_json = Vec::new();
        leaves(&serde_json::to_value(&o).unwrap(), "", &mut from_json);
        let mut cols = Outer::column_names();
        cols.push("params".into()); // in the JSON, not a column
        cols.sort();
        from_json.sort();
        assert_eq!(cols, from_json);
        let _ = o.hidden;
    }
}
