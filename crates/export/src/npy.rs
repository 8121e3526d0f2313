//! NumPy's files written without NumPy: `.npy` arrays (format 1.0: little-endian `float64`,
//! fixed-width unicode, or a pickled object), `.npz` archives (a ZIP of stored `.npy` entries),
//! and the few pickle opcodes a list of dicts of numbers and strings needs (protocol 2).
//!
//! In: shapes and values. Out: the files' bytes, which `numpy.load` reads (objects with
//! `allow_pickle=True`).

use crate::ExportError;

/// An array's contents.
#[derive(Debug, Clone, PartialEq)]
pub enum Data {
    /// `float64`, C order.
    F64(Vec<f64>),
    /// Fixed-width unicode strings (`<U{n}`, n the longest).
    Str(Vec<String>),
}

/// A value of a pickled object.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A float.
    Float(f64),
    /// An integer.
    Int(i32),
    /// A string.
    Str(String),
    /// A list.
    List(Vec<Value>),
    /// A dict with string keys, in this order.
    Dict(Vec<(String, Value)>),
}

fn header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims = match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")),
    };
    let mut h = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {dims}, }}");
    // Magic (6) + version (2) + length (2) + header, padded with spaces to 64 bytes, then '\n'.
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(h.len() as u16).to_le_bytes());
    out.extend_from_slice(h.as_bytes());
    out
}

/// The `.npy` bytes of an array of `shape`.
pub fn array(shape: &[usize], data: &Data) -> Result<Vec<u8>, ExportError> {
    let count: usize = shape.iter().product();
    let len = match data {
        Data::F64(v) => v.len(),
        Data::Str(v) => v.len(),
    };
    if len != count {
        return Err(ExportError::Input(format!(
            "an array of shape {shape:?} needs {count} values, not {len}"
        )));
    }
    Ok(match data {
        Data::F64(v) => {
            let mut out = header("<f8", shape);
            for x in v {
                out.extend_from_slice(&x.to_le_bytes());
            }
            out
        }
        Data::Str(v) => {
            let width = v.iter().map(|s| s.chars().count()).max().unwrap_or(0).max(1);
            let mut out = header(&format!("<U{width}"), shape);
            for s in v {
                let n = s.chars().count();
                for c in s.chars() {
                    out.extend_from_slice(&u32::from(c).to_le_bytes());
                }
                out.extend(std::iter::repeat_n(0u8, 4 * (width - n)));
            }
            out
        }
    })
}

fn pickle_into(v: &Value, out: &mut Vec<u8>) {
    match v {
        Value::Float(x) => {
            out.push(b'G');
            out.extend_from_slice(&x.to_be_bytes());
        }
        Value::Int(i) => {
            out.push(b'J');
            out.extend_from_slice(&i.to_le_bytes());
        }
        Value::Str(s) => {
            out.push(b'X');
            out.extend_from_slice(&(s.len() as u32).to_le_bytes());
            out.extend_from_slice(s.as_bytes());
        }
        Value::List(items) => {
            out.extend_from_slice(b"](");
            for i in items {
                pickle_into(i, out);
            }
            out.push(b'e');
        }
        Value::Dict(items) => {
            out.extend_from_slice(b"}(");
            for (k, i) in items {
                pickle_into(&Value::Str(k.clone()), out);
                pickle_into(i, out);
            }
            out.push(b'u');
        }
    }
}

/// `v` pickled (protocol 2).
pub fn pickle(v: &Value) -> Vec<u8> {
    let mut out = vec![0x80, 2];
    pickle_into(v, &mut out);
    out.push(b'.');
    out
}

/// The `.npy` bytes of a list of objects, which `numpy.load(..., allow_pickle=True)` returns
/// as that list (index it as the array `numpy.save` would have written).
pub fn objects(items: Vec<Value>) -> Vec<u8> {
    let mut out = header("|O", &[items.len()]);
    out.extend(pickle(&Value::List(items)));
    out
}

/// A ZIP archive of `entries` (name, bytes), stored without compression: an `.npz`.
pub fn npz(entries: &[(String, Vec<u8>)]) -> Result<Vec<u8>, ExportError> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    let too_big =
        || ExportError::Input("an .npz entry over 4 GiB needs ZIP64, which semgrasp does not write".into());
    for (name, data) in entries {
        let offset = u32::try_from(out.len()).map_err(|_| too_big())?;
        let size = u32::try_from(data.len()).map_err(|_| too_big())?;
        let crc = crc32fast::hash(data);
        let fixed = |sig: u32, central: bool| {
            let mut h = sig.to_le_bytes().to_vec();
            if central {
                h.extend_from_slice(&20u16.to_le_bytes()); // made by
            }
            h.extend_from_slice(&20u16.to_le_bytes()); // needed
            h.extend_from_slice(&0u16.to_le_bytes()); // flags
            h.extend_from_slice(&0u16.to_le_bytes()); // stored
            h.extend_from_slice(&0u16.to_le_bytes()); // time
            h.extend_from_slice(&0x21u16.to_le_bytes()); // 1980-01-01
            h.extend_from_slice(&crc.to_le_bytes());
            h.extend_from_slice(&size.to_le_bytes());
            h.extend_from_slice(&size.to_le_bytes());
            h.extend_from_slice(&(name.len() as u16).to_le_bytes());
            h.extend_from_slice(&0u16.to_le_bytes()); // extra
            h
        };
        out.extend(fixed(0x0403_4b50, false));
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(data);
        let mut c = fixed(0x0201_4b50, true);
        c.extend_from_slice(&[0; 8]); // comment length, disk, internal and external attributes
        c.extend_from_slice(&[0; 2]);
        c.extend_from_slice(&offset.to_le_bytes());
        c.extend_from_slice(name.as_bytes());
        central.extend(c);
    }
    let start = u32::try_from(out.len()).map_err(|_| too_big())?;
    let n = entries.len() as u16;
    out.extend(central.iter());
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&[0; 4]);
    out.extend_from_slice(&n.to_le_bytes());
    out.extend_from_slice(&n.to_le_bytes());
    out.extend_from_slice(&(central.len() as u32).to_le_bytes());
    out.extend_from_slice(&start.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_are_padded_to_64_bytes_and_name_the_shape() {
        let a = array(&[2, 3], &Data::F64(vec![0.0; 6])).unwrap();
        let hl = u16::from_le_bytes([a[8], a[9]]) as usize;
        assert_eq!((10 + hl) % 64, 0);
        assert!(std::str::from_utf8(&a[10..10 + hl]).unwrap().contains("'shape': (2, 3)"));
        assert_eq!(a.len(), 10 + hl + 48);
        assert!(array(&[2], &Data::F64(vec![1.0])).is_err());
    }

    #[test]
    fn a_central_directory_entry_is_46_bytes_and_its_name() {
        let z = npz(&[("a.npy".into(), vec![1, 2, 3])]).unwrap();
        // local header 30 + name 5 + data 3, central 46 + 5, end 22.
        assert_eq!(z.len(), 30 + 5 + 3 + 46 + 5 + 22);
        assert_eq!(&z[z.len() - 22..z.len() - 18], &0x0605_4b50u32.to_le_bytes());
    }
}
