//! What a check of one key is made of: the key (`manipulator.active_length_m[2]`), its number,
//! and the [`Bound`] it must lie in, with the words an error says the bound in. The bounds
//! themselves, and the list of checks, are in `validate.rs`.

use super::*;

/// The error of a value outside what `key` allows.
pub(super) fn range_err(
    key: &str,
    value: impl std::fmt::Display,
    allowed: &'static str,
) -> SimError {
    SimError::OutOfRange {
        key: key.to_string(),
        value: value.to_string(),
        allowed,
    }
}

/// A dotted key of the file, with up to two indices into an array
/// (`manipulator.base_m[1][0]`). Formatted only when a check fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Key {
    /// The dotted key without indices, as it is written in the file.
    pub(super) name: &'static str,
    /// The indices into the key's array, outermost first.
    pub(super) at: [Option<usize>; 2],
}

impl Key {
    /// A key without an index.
    pub(super) const fn new(name: &'static str) -> Self {
        Self {
            name,
            at: [None, None],
        }
    }

    /// Entry `i` of this key's array (the inner index when there is one already).
    pub(super) const fn at(self, i: usize) -> Self {
        let at = match self.at {
            [None, _] => [Some(i), None],
            [outer, _] => [outer, Some(i)],
        };
        Self { at, ..self }
    }
}

impl std::fmt::Display for Key {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)?;
        for i in self.at.into_iter().flatten() {
            write!(f, "[{i}]")?;
        }
        Ok(())
    }
}

/// The number a key holds: a real number, or a count (a `usize`, `u32` or `u64` field).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Number {
    /// An `f64` field.
    Real(f64),
    /// An unsigned integer field.
    Int(u64),
}

impl From<f64> for Number {
    fn from(v: f64) -> Self {
        Number::Real(v)
    }
}

impl From<u64> for Number {
    fn from(v: u64) -> Self {
        Number::Int(v)
    }
}

impl From<u32> for Number {
    fn from(v: u32) -> Self {
        Number::Int(v.into())
    }
}

impl From<usize> for Number {
    fn from(v: usize) -> Self {
        // usize is at most 64 bits on every target Rust supports.
        Number::Int(v as u64)
    }
}

impl std::fmt::Display for Number {
    /// As the field itself displays (`0.5`, `NaN`, `inf`, `720`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Number::Real(v) => v.fmt(f),
            Number::Int(v) => v.fmt(f),
        }
    }
}

/// Where an interval of real numbers ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Edge {
    /// At `x`, `x` excluded.
    Open(f64),
    /// At `x`, `x` included.
    Closed(f64),
    /// Nowhere: only finiteness bounds the number on this side.
    Unbounded,
}

/// The numbers a bound admits.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Range {
    /// Finite real numbers between two edges. An integer field is compared as a real.
    Real { lo: Edge, hi: Edge },
    /// Integers in `lo ..= hi`, and 0 too when `or_zero`. A real field never fits.
    Int { lo: u64, hi: u64, or_zero: bool },
}

/// The values one key admits, and how an error says so (the `allowed` of
/// [`SimError::OutOfRange`], fixed text because the error's field is `&'static str`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Bound {
    range: Range,
    /// The words of the error.
    pub(super) allowed: &'static str,
}

impl Bound {
    /// Finite numbers between `lo` and `hi`.
    pub(super) const fn real(lo: Edge, hi: Edge, allowed: &'static str) -> Self {
        Self {
            range: Range::Real { lo, hi },
            allowed,
        }
    }

    /// The integers `lo ..= hi`.
    pub(super) const fn int(lo: u64, hi: u64, allowed: &'static str) -> Self {
        Self {
            range: Range::Int {
                lo,
                hi,
                or_zero: false,
            },
            allowed,
        }
    }

    /// 0 and the integers `lo ..= hi`.
    pub(super) const fn zero_or_int(lo: u64, hi: u64, allowed: &'static str) -> Self {
        Self {
            range: Range::Int {
                lo,
                hi,
                or_zero: true,
            },
            allowed,
        }
    }

    /// Whether `v` lies in the bound. NaN and the infinities never do.
    pub(super) fn admits(&self, v: Number) -> bool {
        match (self.range, v) {
            (Range::Real { lo, hi }, v) => {
                let x = match v {
                    Number::Real(x) => x,
                    // Exact for every count a scenario holds (below 2^53).
                    Number::Int(n) => n as f64,
                };
                let above = match lo {
                    Edge::Open(a) => x > a,
                    Edge::Closed(a) => x >= a,
                    Edge::Unbounded => true,
                };
                let below = match hi {
                    Edge::Open(b) => x < b,
                    Edge::Closed(b) => x <= b,
                    Edge::Unbounded => true,
                };
                x.is_finite() && above && below
            }
            (Range::Int { lo, hi, or_zero }, Number::Int(n)) => {
                (or_zero && n == 0) || (lo..=hi).contains(&n)
            }
            (Range::Int { .. }, Number::Real(_)) => false,
        }
    }

    /// Ok if `v` lies in the bound, else the error naming `key`.
    pub(super) fn check(&self, key: Key, v: Number) -> Result<(), SimError> {
        if self.admits(v) {
            Ok(())
        } else {
            Err(range_err(&key.to_string(), v, self.allowed))
        }
    }

    /// Values just outside the bound (the next number past each edge, NaN and the
    /// infinities for a real bound), for tests. Ordered from below to above.
    #[cfg(test)]
    pub(super) fn refused_examples(&self) -> Vec<Number> {
        let mut out = Vec::new();
        match self.range {
            Range::Real { lo, hi } => {
                match lo {
                    Edge::Open(a) => out.push(Number::Real(a)),
                    Edge::Closed(a) => out.push(Number::Real(a.next_down())),
                    Edge::Unbounded => {}
                }
                match hi {
                    Edge::Open(b) => out.push(Number::Real(b)),
                    Edge::Closed(b) => out.push(Number::Real(b.next_up())),
                    Edge::Unbounded => {}
                }
                out.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY].map(Number::Real));
            }
            Range::Int { lo, hi, or_zero } => {
                if lo > u64::from(or_zero) {
                    out.push(Number::Int(lo - 1));
                }
                if let Some(n) = hi.checked_add(1) {
                    out.push(Number::Int(n));
                }
            }
        }
        out
    }

    /// Values just inside the bound (each closed edge, the next number inside an open one),
    /// for tests.
    #[cfg(test)]
    pub(super) fn admitted_examples(&self) -> Vec<Number> {
        match self.range {
            Range::Real { lo, hi } => {
                let lo = match lo {
                    Edge::Open(a) => a.next_up(),
                    Edge::Closed(a) => a,
                    Edge::Unbounded => f64::MIN,
                };
                let hi = match hi {
                    Edge::Open(b) => b.next_down(),
                    Edge::Closed(b) => b,
                    Edge::Unbounded => f64::MAX,
                };
                vec![Number::Real(lo), Number::Real(hi)]
            }
            Range::Int { lo, hi, or_zero } => {
                let mut out = vec![Number::Int(lo), Number::Int(hi)];
                if or_zero {
                    out.push(Number::Int(0));
                }
                out
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_names_its_indices_outermost_first() {
        let k = Key::new("manipulator.base_m");
        assert_eq!(k.to_string(), "manipulator.base_m");
        assert_eq!(k.at(2).to_string(), "manipulator.base_m[2]");
        assert_eq!(k.at(2).at(1).to_string(), "manipulator.base_m[2][1]");
    }

    #[test]
    fn a_number_displays_as_its_field() {
        assert_eq!(Number::from(-0.5).to_string(), (-0.5f64).to_string());
        assert_eq!(Number::from(f64::NAN).to_string(), "NaN");
        assert_eq!(Number::from(f64::INFINITY).to_string(), "inf");
        assert_eq!(Number::from(720usize).to_string(), "720");
        assert_eq!(Number::from(u64::MAX).to_string(), u64::MAX.to_string());
    }

    #[test]
    fn each_kind_of_edge_admits_and_refuses_where_it_says() {
        use Edge::*;
        let open = Bound::real(Open(0.0), Open(1.0), "0 < x < 1");
        let closed = Bound::real(Closed(0.0), Closed(1.0), "0 <= x <= 1");
        let free = Bound::real(Unbounded, Unbounded, "a finite number");
        let r = Number::Real;
        for (b, yes, no) in [
            (
                open,
                &[1e-300, 0.5, 1.0 - f64::EPSILON][..],
                &[0.0, -0.0, 1.0][..],
            ),
            (
                closed,
                &[0.0, -0.0, 1.0][..],
                &[-1e-300, 1.0 + f64::EPSILON][..],
            ),
            (free, &[f64::MIN, f64::MAX, 0.0][..], &[][..]),
        ] {
            for &x in yes {
                assert!(b.admits(r(x)), "{}: {x}", b.allowed);
            }
            for &x in no
                .iter()
                .chain(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY])
            {
                assert!(!b.admits(r(x)), "{}: {x}", b.allowed);
            }
        }
        // A count compared with a real bound is compared as a real.
        assert!(!open.admits(Number::Int(0)) && closed.admits(Number::Int(1)));
    }

    #[test]
    fn an_integer_bound_admits_its_ends_and_zero_only_when_asked() {
        let b = Bound::int(8, 100, "8 ..= 100");
        let z = Bound::zero_or_int(4, u64::MAX, "0 or >= 4");
        let n = Number::Int;
        assert!(b.admits(n(8)) && b.admits(n(100)));
        assert!(!b.admits(n(7)) && !b.admits(n(101)) && !b.admits(n(0)));
        assert!(z.admits(n(0)) && z.admits(n(4)) && z.admits(n(u64::MAX)));
        assert!(!z.admits(n(1)) && !z.admits(n(3)));
        // A real field never fits an integer bound, not even an integral one.
        assert!(!b.admits(Number::Real(8.0)));
    }

    #[test]
    fn the_examples_lie_where_they_say() {
        use Edge::*;
        for b in [
            Bound::real(Open(0.0), Unbounded, ""),
            Bound::real(Closed(1e-7), Closed(0.01), ""),
            Bound::real(Unbounded, Open(3.0), ""),
            Bound::int(0, 10, ""),
            Bound::int(2, u64::MAX, ""),
            Bound::zero_or_int(4, 9, ""),
        ] {
            assert!(!b.refused_examples().is_empty(), "{b:?}");
            for v in b.refused_examples() {
                assert!(!b.admits(v), "{b:?} admits {v}");
            }
            for v in b.admitted_examples() {
                assert!(b.admits(v), "{b:?} refuses {v}");
            }
        }
    }

    #[test]
    fn a_failed_check_names_the_key_the_value_and_the_bound() {
        let b = Bound::real(Edge::Open(0.0), Edge::Unbounded, "a finite number > 0");
        let e = b
            .check(
                Key::new("manipulator.active_length_m").at(2),
                Number::Real(-1.0),
            )
            .unwrap_err();
        match e {
            SimError::OutOfRange {
                key,
                value,
                allowed,
            } => {
                assert_eq!(key, "manipulator.active_length_m[2]");
                assert_eq!(value, "-1");
                assert_eq!(allowed, "a finite number > 0");
            }
            other => panic!("{other}"),
        }
        assert!(b.check(Key::new("x"), Number::Real(1.0)).is_ok());
    }
}
