//! A task's JSON as CSV cells: the value at a column's dotted path.

use serde_json::Value;

/// The value at a dotted path of `v`, as a CSV cell: numbers in their shortest
/// exact form, strings as they are, lists and objects as JSON, null as empty.
///
/// ```
/// let v = serde_json::json!({"a": {"b": 0.1}, "l": [1, 2], "n": null});
/// assert_eq!(epiflex::sweep::cell(&v, "a.b"), "0.1");
/// assert_eq!(epiflex::sweep::cell(&v, "l"), "[1,2]");
/// assert_eq!(epiflex::sweep::cell(&v, "n"), "");
/// assert_eq!(epiflex::sweep::cell(&v, "missing"), "");
/// ```
pub fn cell(v: &Value, path: &str) -> String {
    let mut at = v;
    for key in path.split('.') {
        match at.get(key) {
            Some(x) => at = x,
            None => return String::new(),
        }
    }
    match at {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        Value::Number(n) => n.to_string(),
        Value::Bool(b) => b.to_string(),
        other => other.to_string(),
    }
}

/// The dotted paths of every leaf of `v` (lists are leaves), `params` apart:
/// what a task's columns must hold.
pub fn leaves(v: &Value) -> Vec<String> {
    fn go(v: &Value, prefix: &str, out: &mut Vec<String>) {
        if let Value::Object(m) = v {
            for (k, x) in m {
                if prefix.is_empty() && k == "params" {
                    continue;
                }
                let path = crate::schema::join(prefix, k);
                if x.is_object() {
                    go(x, &path, out);
                } else {
                    out.push(path);
                }
            }
        }
    }
    let mut out = Vec::new();
    go(v, "", &mut out);
    out
}
