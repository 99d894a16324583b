//! Rule bases: 7 × 7 tables mapping (label of e, label of de) to a label of Δu.

use crate::membership::Label::{self, *};

/// A complete rule base. `rule(e, de)` is the consequent of "IF e is `e` AND de is `de`".
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RuleBase {
    /// `by_de[de][e]`, both indexed NL (0) .. PL (6).
    by_de: [[Label; 7]; 7],
    /// `sharing[de][e]`: which of the four rules of the cell with lower labels (e, de) share a
    /// consequent, as [`sharing_index`] packs it (derived from `by_de` when built).
    sharing: [[u8; 6]; 6],
}

/// Which of four consequents are equal, as a 6-bit index: bit b set when pair b of (0,1), (0,2),
/// (0,3), (1,2), (1,3), (2,3) has the same label.
pub(crate) const fn sharing_index(o: [Label; 4]) -> u8 {
    let o = [o[0] as u8, o[1] as u8, o[2] as u8, o[3] as u8];
    (o[0] == o[1]) as u8
        | ((o[0] == o[2]) as u8) << 1
        | ((o[0] == o[3]) as u8) << 2
        | ((o[1] == o[2]) as u8) << 3
        | ((o[1] == o[3]) as u8) << 4
        | ((o[2] == o[3]) as u8) << 5
}

impl RuleBase {
    /// Builds a rule base from a table laid out like the paper's Table I: rows are de from **PL down to
    /// NL**, columns are e from NL to PL.
    pub const fn from_printed(rows_pl_first: [[Label; 7]; 7]) -> RuleBase {
        let mut by_de = [[ZR; 7]; 7];
        let mut r = 0;
        while r < 7 {
            by_de[6 - r] = rows_pl_first[r];
            r += 1;
        }
        RuleBase::from_table(by_de)
    }

    /// Builds the diagonal rule base `Δu = clamp(i_e + i_de)` with indices −3..3.
    pub const fn diagonal() -> RuleBase {
        let mut by_de = [[ZR; 7]; 7];
        let mut d = 0;
        while d < 7 {
            let mut e = 0;
            while e < 7 {
                by_de[d][e] = Label::from_index_saturating(e as i32 + d as i32 - 3);
                e += 1;
            }
            d += 1;
        }
        RuleBase::from_table(by_de)
    }

    const fn from_table(by_de: [[Label; 7]; 7]) -> RuleBase {
        let mut sharing = [[0u8; 6]; 6];
        let mut d = 0;
        while d < 6 {
            let mut e = 0;
            while e < 6 {
                sharing[d][e] = sharing_index([
                    by_de[d][e],
                    by_de[d][e + 1],
                    by_de[d + 1][e],
                    by_de[d + 1][e + 1],
                ]);
                e += 1;
            }
            d += 1;
        }
        RuleBase { by_de, sharing }
    }

    /// The consequent label for the antecedents (`e`, `de`).
    #[inline]
    pub const fn rule(&self, e: Label, de: Label) -> Label {
        self.by_de[de.index()][e.index()]
    }

    /// The consequent by indices NL = 0 .. PL = 6; larger indices saturate at PL, so this never panics.
    #[inline]
    pub const fn rule_index(&self, e: usize, de: usize) -> Label {
        let e = if e > 6 { 6 } else { e };
        let de = if de > 6 { 6 } else { de };
        self.by_de[de][e]
    }

    /// The consequents of the 2 × 2 cell of rules with lower labels `e`, `de` (each clamped to
    /// 0..=5): (e, de), (e+1, de), (e, de+1), (e+1, de+1) as label indices — the four rules that
    /// can fire together — and which of them share a label ([`sharing_index`]).
    #[inline]
    pub(crate) const fn cell(&self, e: usize, de: usize) -> ([usize; 4], u8) {
        let e = if e > 5 { 5 } else { e };
        let de = if de > 5 { 5 } else { de };
        let (lo, hi) = (&self.by_de[de], &self.by_de[de + 1]);
        (
            [
                lo[e] as usize,
                lo[e + 1] as usize,
                hi[e] as usize,
                hi[e + 1] as usize,
            ],
            self.sharing[de][e],
        )
    }

    /// True if `rule(−e, −de) = −rule(e, de)` for every cell (odd symmetry of the control surface).
    pub const fn is_odd_symmetric(&self) -> bool {
        let mut d = 0;
        while d < 7 {
            let mut e = 0;
            while e < 7 {
                if self.by_de[6 - d][6 - e] as u8 != self.by_de[d][e].negated() as u8 {
                    return false;
                }
                e += 1;
            }
            d += 1;
        }
        true
    }
}

/// Table I of Neto et al. exactly as printed (first row de = PL, columns e = NL..PL).
///
/// Note that the whole e = ZR column is `zr`: whenever the error is exactly zero the increment is zero,
/// whatever the change of error — so with this table the controller cannot brake on de alone. The table is
/// odd-symmetric. See [`MACVICAR_WHELAN`] for the classic diagonal table.
pub const TABLE_1: RuleBase = RuleBase::from_printed([
    [NL, NM, NS, ZR, PM, PL, PL], // de = PL
    [NL, NL, NM, ZR, PM, PL, PL], // de = PM
    [NL, NL, NS, ZR, PS, PL, PL], // de = PS
    [NL, NM, NS, ZR, PS, PM, PL], // de = ZR
    [NL, NL, NS, ZR, PS, PL, PL], // de = NS
    [NL, NL, NM, ZR, PM, PL, PL], // de = NM
    [NL, NL, NM, ZR, PS, PM, PL], // de = NL
]);

/// The diagonal PI-like rule base of MacVicar-Whelan: output index = clamp(i_e + i_de).
pub const MACVICAR_WHELAN: RuleBase = RuleBase::diagonal();
