//! Bit-exact binary columns: little-endian f64, f32 and u32 arrays, and a content hash.
//!
//! In: slices of numbers. Out: BLOB bytes that decode to the same bits, and back; a wrong
//! length is an error naming the column.

use super::StoreError;

/// f64 values as little-endian bytes.
pub fn f64s(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// f32 values as little-endian bytes.
pub fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// u32 values as little-endian bytes.
pub fn u32s(v: &[u32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn chunks<const N: usize>(b: &[u8], column: &str) -> Result<Vec<[u8; N]>, StoreError> {
    if !b.len().is_multiple_of(N) {
        return Err(StoreError::Corrupt(format!(
            "column {column}: {} bytes is not a multiple of {N}",
            b.len()
        )));
    }
    Ok(b.chunks_exact(N).map(|c| c.try_into().unwrap_or([0; N])).collect())
}

/// Decodes f64 values.
pub fn to_f64s(b: &[u8], column: &str) -> Result<Vec<f64>, StoreError> {
    Ok(chunks::<8>(b, column)?.into_iter().map(f64::from_le_bytes).collect())
}

/// Decodes f32 values.
pub fn to_f32s(b: &[u8], column: &str) -> Result<Vec<f32>, StoreError> {
    Ok(chunks::<4>(b, column)?.into_iter().map(f32::from_le_bytes).collect())
}

/// Decodes u32 values.
pub fn to_u32s(b: &[u8], column: &str) -> Result<Vec<u32>, StoreError> {
    Ok(chunks::<4>(b, column)?.into_iter().map(u32::from_le_bytes).collect())
}

/// FNV-1a, 64 bits, as 16 hex digits: a content identity (not a security hash).
pub fn hash(parts: &[&[u8]]) -> String {
    let mut h = semgrasp_core::fnv::Fnv::new();
    for p in parts {
        h.eat(p.iter().copied().chain((p.len() as u64).to_le_bytes()));
    }
    format!("{:016x}", h.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_are_bit_exact_and_bad_lengths_are_errors() {
        let v = [0.1, -0.0, f64::MIN_POSITIVE, 1e300, std::f64::consts::PI];
        let back = to_f64s(&f64s(&v), "x").unwrap();
        assert!(v.iter().zip(&back).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert_eq!(to_u32s(&u32s(&[1, u32::MAX]), "t").unwrap(), vec![1, u32::MAX]);
        assert!(to_f64s(&[0; 7], "x").is_err());
        assert_ne!(hash(&[b"ab", b"c"]), hash(&[b"a", b"bc"]));
    }
}
