//! Named random streams: one scenario seed, split per stage and per item.
//!
//! Every random choice in imitate comes from a [`ChaCha8Rng`] obtained here. The seed fixes the
//! key; the stream number is a hash of a stage name and an index (a demonstration number, a
//! restart, a state count), so that results depend neither on thread count nor on the order in
//! which parallel work is scheduled.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A reproducible generator for item `index` of the stage called `name`, under `seed`.
///
/// Distinct `(name, index)` pairs give independent ChaCha streams of the same key.
pub fn stream(seed: u64, name: &str, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(fnv1a(name.as_bytes()) ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    rng
}

/// The seed of the other task's teacher in a run of seed `seed`: that teacher gives the
/// demonstration the recognition must reject, so its streams must differ from the task's own
/// teacher's. Fixed bits flipped; kept as the one derived seed of the crate.
pub fn other_task(seed: u64) -> u64 {
    seed ^ 0x0123_4567_89ab_cdef
}

/// FNV-1a, 64 bit: a stable hash (std's `DefaultHasher` is not guaranteed stable across releases).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn same_name_and_index_give_the_same_numbers() {
        let a: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(7, "kmeans", 3), |r, _: u64| Some(r.random()))
            .collect();
        let b: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(7, "kmeans", 3), |r, _: u64| Some(r.random()))
            .collect();
        assert_eq!(a, b);
    }

    #[test]
    fn different_streams_differ() {
        let x: u64 = stream(7, "kmeans", 3).random();
        let y: u64 = stream(7, "kmeans", 4).random();
        let z: u64 = stream(7, "teach", 3).random();
        let w: u64 = stream(8, "kmeans", 3).random();
        assert!(x != y && x != z && x != w);
    }

    #[test]
    fn fnv_matches_reference_vector() {
        // Published FNV-1a 64 test vector: "a" -> 0xaf63dc4c8601ec8c.
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
