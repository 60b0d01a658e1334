//! Core errors and panics to the Python exceptions defined in `vbikit.errors`, and the
//! guard every binding runs the core in (panics caught, Ctrl-C seen during preparation).

use std::cell::RefCell;

use pyo3::exceptions::{PyKeyboardInterrupt, PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use vbikit_core::CoreError;

thread_local! {
    /// The Python exception (KeyboardInterrupt, or whatever a signal handler raised) seen by
    /// the interrupt check of [`guarded`], handed back by [`to_py_err`] for `Interrupted`.
    static PENDING: RefCell<Option<PyErr>> = const { RefCell::new(None) };
}

/// Map a core error to `vbikit.errors.ConfigError(field, value, rule)`,
/// `vbikit.errors.SolverError(message, step, time)`, `MemoryError` or the interrupt's own
/// exception (plain ValueError/RuntimeError if the Python package cannot be imported).
pub fn to_py_err(py: Python<'_>, e: CoreError) -> PyErr {
    let text = e.to_string();
    let class = |name: &str| py.import("vbikit.errors").and_then(|m| m.getattr(name));
    let made = match &e {
        CoreError::Config { field, value, rule } => class("ConfigError").and_then(|c| c.call1((field.as_str(), value.as_str(), rule.as_str()))),
        CoreError::Solver { step, time, message } => class("SolverError").and_then(|c| c.call1((message.as_str(), *step, *time))),
        CoreError::OutOfMemory { .. } => return PyMemoryError::new_err(text),
        CoreError::Interrupted => {
            return PENDING.with(|p| p.borrow_mut().take()).unwrap_or_else(|| PyKeyboardInterrupt::new_err("interrupted"));
        }
    };
    match made {
        Ok(instance) => PyErr::from_value(instance),
        Err(_) => match e {
            CoreError::Config { .. } => PyValueError::new_err(text),
            _ => PyRuntimeError::new_err(text),
        },
    }
}

/// Run `f` (usually with the GIL released) catching panics, so no Rust panic reaches Python
/// as a crash (a panic becomes a `SolverError` that says it is an internal error), with an
/// interrupt check installed for the core's long preparation loops: it re-attaches to Python
/// and looks at its signal flag (Ctrl-C), at most every 50 ms.
pub fn guarded<T>(f: impl FnOnce() -> Result<T, CoreError> + std::panic::UnwindSafe) -> Result<T, CoreError> {
    PENDING.with(|p| p.borrow_mut().take());
    let check = Box::new(|| {
        Python::attach(|py| match py.check_signals() {
            Ok(()) => false,
            Err(e) => {
                PENDING.with(|p| *p.borrow_mut() = Some(e));
                true
            }
        })
    });
    let outcome = vbikit_core::interrupt::with_check(check, || std::panic::catch_unwind(f));
    match outcome {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(CoreError::Solver { step: 0, time: 0.0, message: format!("internal error (please report): {what}") })
        }
    }
}

/// Parse a JSON configuration. serde's message names no field, so the error is reported on
/// the dotted path of the value at serde's error position (`profiles[0].n_harmonics`;
/// inside a `type`-tagged table, whose fields serde reads as a whole, the table's path), with
/// serde's reason and without its line and column (in JSON the user never wrote).
pub fn parse_json<T: serde::de::DeserializeOwned>(what: &str, json: &str) -> Result<T, CoreError> {
    serde_json::from_str(json).map_err(|e| {
        let offset = byte_offset(json, e.line(), e.column());
        let (path, value) = json_path_at(json, offset);
        let field = if path.is_empty() { what.to_string() } else { path };
        let reason = e.to_string();
        let reason = reason.rsplit_once(" at line ").map_or(reason.as_str(), |(r, _)| r).to_string();
        CoreError::config(field, if value.is_empty() { "JSON".to_string() } else { value }, format!("cannot be read: {reason}"))
    })
}

/// Byte offset of serde's 1-based (line, column); column 0 means "at the line's start".
fn byte_offset(json: &str, line: usize, column: usize) -> usize {
    let mut start = 0;
    for (i, l) in json.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            return (start + column.saturating_sub(1)).min(json.len());
        }
        start += l.len();
    }
    json.len()
}

/// The dotted path (`a.b[2].c`) of the innermost value that contains byte `offset` of
/// `json` (or that ended just before it), and that value's text when it is a scalar.
fn json_path_at(json: &str, offset: usize) -> (String, String) {
    enum Frame {
        Object(Option<String>),
        Array(usize),
    }
    let b = json.as_bytes();
    let mut stack: Vec<Frame> = Vec::new();
    let mut i = 0;
    let mut expecting_key = false;
    let mut last_scalar = (0usize, 0usize);
    while i < b.len() && i <= offset {
        match b[i] {
            b'{' => {
                stack.push(Frame::Object(None));
                expecting_key = true;
            }
            b'[' => {
                stack.push(Frame::Array(0));
                expecting_key = false;
            }
            b'}' | b']' => {
                if i >= offset {
                    break; // serde stopped at this table's end: the error is the table's
                }
                stack.pop();
                expecting_key = false;
            }
            b',' if i >= offset => break, // serde stopped just after the value before it
            b',' => match stack.last_mut() {
                Some(Frame::Array(k)) => *k += 1,
                Some(Frame::Object(key)) => {
                    *key = None;
                    expecting_key = true;
                }
                None => {}
            },
            b'"' => {
                let start = i + 1;
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                if expecting_key {
                    if let Some(Frame::Object(key)) = stack.last_mut() {
                        *key = Some(json[start..i.min(b.len())].to_string());
                    }
                    expecting_key = false;
                } else {
                    last_scalar = (start - 1, (i + 1).min(b.len()));
                }
            }
            c if c == b'-' || c.is_ascii_alphanumeric() => {
                let start = i;
                while i + 1 < b.len() && (b[i + 1] == b'.' || b[i + 1] == b'+' || b[i + 1] == b'-' || b[i + 1].is_ascii_alphanumeric()) {
                    i += 1;
                }
                last_scalar = (start, i + 1);
            }
            _ => {}
        }
        i += 1;
    }
    let mut path = String::new();
    for f in &stack {
        match f {
            Frame::Object(Some(k)) => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
            }
            Frame::Object(None) => {}
            Frame::Array(k) => path.push_str(&format!("[{k}]")),
        }
    }
    let value =
        if last_scalar.1 > last_scalar.0 && last_scalar.1 + 2 >= offset.min(b.len()) { json[last_scalar.0..last_scalar.1].to_string() } else { String::new() };
    (path, value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_path_of_the_value_serde_stopped_at() {
        let json = r#"{"time_step": 0.001, "vehicles": [{"speed": {"value": 10}}, {"speed": {"value": "x"}}]}"#;
        let at = json.find("\"x\"").unwrap() + 3;
        assert_eq!(json_path_at(json, at), ("vehicles[1].speed.value".to_string(), "\"x\"".to_string()));
        let at = json.find("0.001").unwrap() + 5;
        assert_eq!(json_path_at(json, at).0, "time_step");
    }

    #[test]
    fn a_wrong_type_is_reported_on_its_field() {
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct Inner {
            every: u64,
        }
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct Outer {
            outputs: Inner,
        }
        match parse_json::<Outer>("simulation", r#"{"outputs": {"every": 18446744073709551616}}"#) {
            Err(CoreError::Config { field, .. }) => assert_eq!(field, "outputs.every"),
            other => panic!("expected a ConfigError, got {other:?}"),
        }
    }
}
