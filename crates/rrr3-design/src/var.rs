//! A design variable: a numeric scenario key (or one element of an array key) and its bounds.

use crate::DesignError;

/// One design variable: `KEY` or `KEY[i]`, between `lo` and `hi`.
#[derive(Clone, Debug, PartialEq)]
pub struct Var {
    name: String,
    key: String,
    index: Option<usize>,
    lo: f64,
    hi: f64,
}

impl Var {
    /// A variable `name` (a dotted scenario key, `KEY[i]` for one element of an array key)
    /// between `lo < hi`, both finite. Whether the scenario has the key, and accepts the
    /// bounds, is checked by [`crate::Problem::new`].
    pub fn new(name: &str, lo: f64, hi: f64) -> Result<Self, DesignError> {
        let name = name.trim();
        let bad = |why: String| DesignError::Vary {
            name: name.to_string(),
            why,
        };
        if name.is_empty() {
            return Err(bad("an empty key".into()));
        }
        for (what, v) in [("LO", lo), ("HI", hi)] {
            if !v.is_finite() {
                return Err(bad(format!("{what} = {v} is not finite")));
            }
        }
        if !(lo < hi) {
            return Err(bad(format!("the bounds {lo}:{hi} are not LO < HI")));
        }
        let (key, index) = match name.strip_suffix(']').and_then(|s| s.split_once('[')) {
            Some((k, i)) => {
                let i: usize = i
                    .parse()
                    .map_err(|_| bad(format!("{i:?} is not an element index")))?;
                (k.to_string(), Some(i))
            }
            None => (name.to_string(), None),
        };
        Ok(Self {
            name: name.to_string(),
            key,
            index,
            lo,
            hi,
        })
    }

    /// `KEY=LO:HI` (the CLI's `--vary`).
    pub fn parse(text: &str) -> Result<Self, DesignError> {
        let (name, range) = text.split_once('=').ok_or_else(|| DesignError::Vary {
            name: text.trim().to_string(),
            why: "expected KEY=LO:HI".into(),
        })?;
        let name = name.trim();
        let bad = |why: String| DesignError::Vary {
            name: name.to_string(),
            why: format!("{why} (expected {name}=LO:HI)"),
        };
        let (lo, hi) = range
            .split_once(':')
            .ok_or_else(|| bad("no LO:HI".into()))?;
        let num = |p: &str| -> Result<f64, DesignError> {
            p.trim()
                .parse()
                .map_err(|_| bad(format!("{p:?} is not a number")))
        };
        Self::new(name, num(lo)?, num(hi)?)
    }

    /// The name as given (`manipulator.base_centre_m[0]`): the name in the outputs.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The scenario key (`manipulator.base_centre_m`).
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The element of an array key, for `KEY[i]`.
    pub fn index(&self) -> Option<usize> {
        self.index
    }

    /// The lower bound.
    pub fn lo(&self) -> f64 {
        self.lo
    }

    /// The upper bound.
    pub fn hi(&self) -> f64 {
        self.hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vary_parses_keys_elements_and_refuses_bad_bounds() {
        let v = Var::parse("manipulator.platform_side_m=0.1:0.2").unwrap();
        assert_eq!(
            (v.key(), v.index(), v.lo(), v.hi()),
            ("manipulator.platform_side_m", None, 0.1, 0.2)
        );
        let v = Var::parse("manipulator.base_centre_m[1]=-0.1:0.3").unwrap();
        assert_eq!((v.key(), v.index()), ("manipulator.base_centre_m", Some(1)));
        for bad in [
            "k=0.2:0.1",
            "k=1:1",
            "k=a:1",
            "k=1",
            "k",
            "k[x]=0:1",
            "k=0:inf",
            "k=nan:1",
            "=0:1",
        ] {
            let e = Var::parse(bad).expect_err(bad).to_string();
            let name = bad.split('=').next().unwrap_or(bad).trim();
            assert!(e.contains(&format!("`{name}`")), "{bad}: {e}");
        }
    }
}
