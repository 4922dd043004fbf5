use std::fmt;
use std::str::FromStr;
use thiserror::Error;

/// The seeds of a sweep: `A..B`, both ends included (as bash's `{A..B}` and Slurm's
/// `--array=A-B`), or a single seed `A`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeedRange {
    /// First seed.
    pub first: u64,
    /// Last seed (included).
    pub last: u64,
}

/// Why a `--seeds` value is not a range.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum SeedRangeError {
    /// Nothing given.
    #[error("--seeds is empty; expected A..B (both included) or a single seed")]
    Empty,
    /// Not of the form `A..B` with whole numbers.
    #[error("--seeds {0:?}: expected A..B with whole numbers, both included (e.g. 1..200)")]
    Malformed(String),
    /// The last seed comes before the first.
    #[error("--seeds {first}..{last}: the range is reversed; write {last}..{first}")]
    Reversed {
        /// First as given.
        first: u64,
        /// Last as given.
        last: u64,
    },
    /// More seeds than a sweep takes.
    #[error("--seeds {first}..{last}: {count} seeds; a sweep takes at most {max}")]
    TooMany {
        /// First seed.
        first: u64,
        /// Last seed.
        last: u64,
        /// Seeds in the range.
        count: u128,
        /// The limit.
        max: u64,
    },
}

impl SeedRange {
    /// Most seeds in one sweep.
    pub const MAX_SEEDS: u64 = 1_000_000;

    /// Number of seeds.
    pub fn len(&self) -> usize {
        (self.last - self.first + 1) as usize
    }

    /// Never empty; for symmetry with [`Self::len`].
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The seeds in order.
    pub fn iter(&self) -> impl Iterator<Item = u64> + '_ {
        self.first..=self.last
    }
}

impl FromStr for SeedRange {
    type Err = SeedRangeError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let t = text.trim();
        if t.is_empty() {
            return Err(SeedRangeError::Empty);
        }
        let number = |s: &str| {
            let s = s.trim();
            if s.is_empty() || !s.bytes().all(|b| b.is_ascii_digit()) {
                return Err(SeedRangeError::Malformed(text.to_string()));
            }
            s.parse::<u64>()
                .map_err(|_| SeedRangeError::Malformed(text.to_string()))
        };
        let (first, last) = match t.split_once("..") {
            Some((a, b)) => (number(a)?, number(b.strip_prefix('=').unwrap_or(b))?),
            None => {
                let a = number(t)?;
                (a, a)
            }
        };
        if last < first {
            return Err(SeedRangeError::Reversed { first, last });
        }
        let count = u128::from(last - first) + 1;
        if count > u128::from(Self::MAX_SEEDS) {
            return Err(SeedRangeError::TooMany {
                first,
                last,
                count,
                max: Self::MAX_SEEDS,
            });
        }
        Ok(Self { first, last })
    }
}

impl fmt::Display for SeedRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}..{}", self.first, self.last)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_both_ends() {
        let r: SeedRange = "1..200".parse().unwrap();
        assert_eq!((r.first, r.last, r.len()), (1, 200, 200));
        assert_eq!("1..=3".parse::<SeedRange>().unwrap().len(), 3);
        assert_eq!(
            "7".parse::<SeedRange>().unwrap().iter().collect::<Vec<_>>(),
            [7]
        );
        assert_eq!(" 5..5 ".parse::<SeedRange>().unwrap().len(), 1);
    }

    #[test]
    fn bad_ranges_say_what_is_wrong() {
        assert_eq!("".parse::<SeedRange>(), Err(SeedRangeError::Empty));
        for bad in [
            "1..", "..4", "a..b", "1...4", "-1..3", "1,2", "1..2..3", "1.5..3",
        ] {
            assert!(
                matches!(bad.parse::<SeedRange>(), Err(SeedRangeError::Malformed(_))),
                "{bad}"
            );
        }
        assert_eq!(
            "9..3".parse::<SeedRange>(),
            Err(SeedRangeError::Reversed { first: 9, last: 3 })
        );
        assert!(matches!(
            "0..18446744073709551615".parse::<SeedRange>(),
            Err(SeedRangeError::TooMany { .. })
        ));
    }
}
