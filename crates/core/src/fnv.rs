//! FNV-1a, 64 bits: the content identity of what semgrasp caches or stores (cache file names,
//! the database's hand and object hashes). Not a security hash.
//!
//! In: bytes, in order. Out: the 64-bit hash of all of them, as if fed at once.

/// An FNV-1a hasher.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// A hasher at the offset basis.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feeds `bytes`.
    pub fn eat(&mut self, bytes: impl IntoIterator<Item = u8>) {
        for b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The hash of everything fed so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::Fnv;

    /// The published FNV-1a 64-bit test vectors (the empty string, "a", "foobar").
    #[test]
    fn fnv1a_64_matches_its_published_test_vectors() {
        let of = |s: &str| {
            let mut h = Fnv::new();
            h.eat(s.bytes());
            h.finish()
        };
        assert_eq!(of(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(of("a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(of("foobar"), 0x8594_4171_f739_67e8);
    }
}
