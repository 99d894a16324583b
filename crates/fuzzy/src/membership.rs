//! Fuzzification: seven triangular labels on the normalised universe [-1, 1].

use crate::FuzzyError;

/// The seven linguistic labels of the paper (section IV-C), ordered from negative to positive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum Label {
    /// Negative large.
    NL = 0,
    /// Negative medium.
    NM = 1,
    /// Negative small.
    NS = 2,
    /// Zero.
    ZR = 3,
    /// Positive small.
    PS = 4,
    /// Positive medium.
    PM = 5,
    /// Positive large.
    PL = 6,
}

impl Label {
    /// All labels in order NL..PL.
    pub const ALL: [Label; 7] = [
        Label::NL,
        Label::NM,
        Label::NS,
        Label::ZR,
        Label::PS,
        Label::PM,
        Label::PL,
    ];

    /// Position of the label, 0 (NL) to 6 (PL).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The label at `index`, clamped into 0..=6 (so a sum of indices saturates at NL/PL).
    pub const fn from_index_saturating(index: i32) -> Label {
        let i = if index < 0 {
            0
        } else if index > 6 {
            6
        } else {
            index
        };
        Label::ALL[i as usize]
    }

    /// The mirrored label (NL ↔ PL, ZR ↔ ZR): used for odd symmetry.
    pub const fn negated(self) -> Label {
        Label::ALL[6 - self.index()]
    }
}

/// Number of labels.
pub const LABELS: usize = 7;

/// A fuzzy partition of [-1, 1] into seven triangles, one per [`Label`].
///
/// Triangle `i` peaks (μ = 1) at centre `c_i` and falls to 0 at the neighbouring centres `c_{i-1}` and
/// `c_{i+1}`, so neighbours cross at μ = 0.5 and the memberships of any input sum to 1 (a Ruspini
/// partition). At most two labels are active for any input, which keeps inference to four rules.
/// The end centres are fixed at -1 and +1; inputs outside the universe are clamped, so NL and PL act as
/// shoulders. On the output side the halves of NL and PL beyond ±1 lie outside the universe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Partition {
    centres: [f64; LABELS],
    /// 1 / (c_{i+1} − c_i), precomputed so fuzzification needs no division.
    inv_width: [f64; LABELS - 1],
}

const UNIFORM_CENTRES: [f64; LABELS] =
    [-1.0, -2.0 / 3.0, -1.0 / 3.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0];

/// The paper's Fig. 6 layout: centres -1, -2/3, -1/3, 0, 1/3, 2/3, 1 (half-width 1/3).
pub const UNIFORM: Partition = match Partition::new(UNIFORM_CENTRES) {
    Ok(p) => p,
    Err(_) => panic!("the uniform partition is valid"),
};

/// Fuzzified input: the lower active label and the memberships of it and its upper neighbour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fuzzified {
    /// Index of the lower active label (0..=5).
    pub lower: usize,
    /// μ of label `lower`.
    pub mu_lower: f64,
    /// μ of label `lower + 1` (= 1 − `mu_lower`).
    pub mu_upper: f64,
}

impl Partition {
    /// Builds a partition from seven centres. They must be finite and strictly increasing, with
    /// `centres[0] == -1` and `centres[6] == 1`. Usable in `const` items.
    pub const fn new(centres: [f64; LABELS]) -> Result<Partition, FuzzyError> {
        let mut i = 0;
        while i < LABELS {
            let c = centres[i];
            let bad = !c.is_finite()
                || (i == 0 && c != -1.0)
                || (i == LABELS - 1 && c != 1.0)
                || (i > 0 && c <= centres[i - 1]);
            if bad {
                return Err(FuzzyError::InvalidPartition {
                    index: i as u8,
                    value: c,
                });
            }
            i += 1;
        }
        let mut inv_width = [0.0; LABELS - 1];
        let mut k = 0;
        while k < LABELS - 1 {
            inv_width[k] = 1.0 / (centres[k + 1] - centres[k]);
            k += 1;
        }
        Ok(Partition { centres, inv_width })
    }

    /// The seven centres, NL..PL.
    pub const fn centres(&self) -> &[f64; LABELS] {
        &self.centres
    }

    /// Fuzzifies `x` (clamped into [-1, 1]; NaN is treated as 0). Returns the two active labels.
    #[inline]
    pub fn fuzzify(&self, x: f64) -> Fuzzified {
        let x = clamp_unit(x);
        let c = &self.centres;
        // Branch-free search for the interval [c_k, c_{k+1}] holding x: count the interior centres
        // at or below x. k ≤ 5 by construction.
        let k = (x >= c[1]) as usize
            + (x >= c[2]) as usize
            + (x >= c[3]) as usize
            + (x >= c[4]) as usize
            + (x >= c[5]) as usize;
        let mu_upper = ((x - c[k]) * self.inv_width[k]).clamp(0.0, 1.0);
        Fuzzified {
            lower: k,
            mu_lower: 1.0 - mu_upper,
            mu_upper,
        }
    }

    /// Membership μ of `label` at `x` (clamped into [-1, 1]); the triangle formula, evaluated directly.
    pub fn membership(&self, label: Label, x: f64) -> f64 {
        let x = clamp_unit(x);
        let i = label.index();
        let c = self.centres[i];
        if x == c {
            return 1.0;
        }
        if x < c {
            if i == 0 {
                return 1.0; // shoulder: x was clamped to -1 = c_0
            }
            let lo = self.centres[i - 1];
            ((x - lo) / (c - lo)).max(0.0)
        } else {
            if i == LABELS - 1 {
                return 1.0;
            }
            let hi = self.centres[i + 1];
            ((hi - x) / (hi - c)).max(0.0)
        }
    }
}

/// Clamps into [-1, 1], mapping NaN to 0 so that a degenerate product (0·∞) cannot poison the output.
#[inline]
pub fn clamp_unit(x: f64) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(-1.0, 1.0)
    }
}
