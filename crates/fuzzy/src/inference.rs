//! Mamdani inference (min for AND, max for aggregation) and defuzzification.

use crate::membership::{Partition, LABELS, UNIFORM};
use crate::rules::{RuleBase, TABLE_1};

/// A fuzzy logic controller core: normalised inputs (ē, dē) in [-1, 1] → normalised output in [-1, 1].
pub trait Flc {
    /// Infers the normalised increment for normalised error `e` and change of error `de`. Inputs outside
    /// [-1, 1] are clamped; NaN is treated as 0. The result is finite and in [-1, 1].
    fn infer(&self, e: f64, de: f64) -> f64;
}

/// How the aggregated output fuzzy set becomes a number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Defuzz {
    /// The paper's equation (5): ΔU = Σ μ_i·c_i / Σ μ_i over the seven output labels, with μ_i the
    /// aggregated (max) strength of label i and c_i its centre.
    #[default]
    Singleton,
    /// The exact centre of area of the union (max) of the output triangles clipped at their strengths,
    /// over the output universe [-1, 1]; computed analytically.
    Centroid,
}

/// Mamdani inference over a 7 × 7 rule base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mamdani {
    /// Partition of the normalised error ē.
    pub e: Partition,
    /// Partition of the normalised change of error dē.
    pub de: Partition,
    /// Partition of the normalised output (triangles and centres used by both defuzzifiers).
    pub out: Partition,
    /// The rule base.
    pub rules: RuleBase,
    /// The defuzzification method.
    pub defuzz: Defuzz,
}

impl Mamdani {
    /// Uniform partitions (Fig. 6) on all three variables, the given rules and defuzzifier.
    pub const fn new(rules: RuleBase, defuzz: Defuzz) -> Mamdani {
        Mamdani {
            e: UNIFORM,
            de: UNIFORM,
            out: UNIFORM,
            rules,
            defuzz,
        }
    }

    /// Aggregated strength of each output label: s_o = max over rules with consequent o of
    /// min(μ_e, μ_de). Only the (at most 2 × 2) active rules are visited.
    #[inline]
    pub fn strengths(&self, e: f64, de: f64) -> [f64; LABELS] {
        let mut s = [0.0f64; LABELS];
        for (o, w) in self.fired(e, de) {
            // Written as a select so it compiles to a max instruction, not a branch.
            s[o] = if w > s[o] { w } else { s[o] };
        }
        s
    }
}

impl Mamdani {
    /// The four rules that can fire for (e, de): (consequent label index, strength min(μ_e, μ_de)).
    /// With a Ruspini partition at most two labels per input are non-zero, so no other rule fires.
    #[inline]
    pub fn fired(&self, e: f64, de: f64) -> [(usize, f64); 4] {
        let fe = self.e.fuzzify(e);
        let fd = self.de.fuzzify(de);
        let rule = |ei: usize, di: usize, em: f64, dm: f64| {
            (
                self.rules.rule_index(ei, di).index(),
                if em < dm { em } else { dm },
            )
        };
        [
            rule(fe.lower, fd.lower, fe.mu_lower, fd.mu_lower),
            rule(fe.lower + 1, fd.lower, fe.mu_upper, fd.mu_lower),
            rule(fe.lower, fd.lower + 1, fe.mu_lower, fd.mu_upper),
            rule(fe.lower + 1, fd.lower + 1, fe.mu_upper, fd.mu_upper),
        ]
    }

    /// Equation (5) from the four rules that can fire, without the per-label array: each rule
    /// contributes its label's aggregated (max) strength at the label's first rule in the cell
    /// and nothing at its repeats, so a label shared by several rules counts once at its
    /// strongest. Which rules share a label is looked up per cell in the rule base, so the whole
    /// sum stays in registers, and it is summed in the order the rules come in: the same value,
    /// bit for bit, as max-aggregating into seven slots and summing them in that order.
    #[inline(always)]
    fn singleton_fired(&self, e: f64, de: f64) -> f64 {
        let fe = self.e.fuzzify(e);
        let fd = self.de.fuzzify(de);
        let ([o0, o1, o2, o3], shared) = self.rules.cell(fe.lower, fd.lower);
        let w0 = min(fe.mu_lower, fd.mu_lower);
        let w1 = min(fe.mu_upper, fd.mu_lower);
        let w2 = min(fe.mu_lower, fd.mu_upper);
        let w3 = min(fe.mu_upper, fd.mu_upper);
        // Strengths are ≥ +0, so 0 is neutral for max and a repeat contributes 0. Which rules share
        // a label changes from cell to cell as the error moves; written as selects, the compiler
        // made data-dependent branches of them. So the rule base keeps each cell's sharing
        // pattern as an index, and the selects are products with its 0/1 factors (w·1 = w and
        // w·0 = +0 exactly).
        let f = &SHARING[shared as usize & 63];
        let s0 = max(max(w0, f[S01] * w1), max(f[S02] * w2, f[S03] * w3));
        let s1 = f[FIRST1] * max(w1, max(f[S12] * w2, f[S13] * w3));
        let s2 = f[FIRST2] * max(w2, f[S23] * w3);
        let s3 = f[FIRST3] * w3;
        let c = self.out.centres();
        let (c0, c1, c2, c3) = (c[o0], c[o1], c[o2], c[o3]);
        // 0.0 + first term, as a running sum from 0 has it (a −0 product becomes +0).
        let num = 0.0 + s0 * c0 + s1 * c1 + s2 * c2 + s3 * c3;
        let den = 0.0 + s0 + s1 + s2 + s3;
        if den > 0.0 {
            num / den
        } else {
            0.0
        }
    }
}

/// min for non-NaN operands, as a select (a `minsd`, not a branch).
#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

// Factors of one sharing pattern of the four rules of a cell (rules 0..3 in `cell` order):
// `S_ij` is 1 when rules i and j have the same consequent, `FIRSTj` is 1 when rule j is the
// first of its label.
const S01: usize = 0;
const S02: usize = 1;
const S03: usize = 2;
const S12: usize = 3;
const S13: usize = 4;
const S23: usize = 5;
const FIRST1: usize = 6;
const FIRST2: usize = 7;
const FIRST3: usize = 8;

/// [`crate::rules::sharing_index`] → the nine 0/1 factors. Indices that no four labels can
/// produce (an equality that is not transitive) are filled the same way and never read.
static SHARING: [[f64; 9]; 64] = {
    let mut t = [[0.0f64; 9]; 64];
    let mut m = 0;
    while m < 64 {
        let (s01, s02, s03) = ((m & 1) as f64, ((m >> 1) & 1) as f64, ((m >> 2) & 1) as f64);
        let (s12, s13, s23) = (
            ((m >> 3) & 1) as f64,
            ((m >> 4) & 1) as f64,
            (m >> 5) as f64,
        );
        t[m] = [
            s01,
            s02,
            s03,
            s12,
            s13,
            s23,
            1.0 - s01,
            (1.0 - s02) * (1.0 - s12),
            (1.0 - s03) * (1.0 - s13) * (1.0 - s23),
        ];
        m += 1;
    }
    t
};

/// max for non-NaN operands, as a select.
#[inline(always)]
fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

impl Mamdani {
    /// The centroid path out of line: inlined, its registers crowded the singleton step it sits
    /// beside in every controller.
    #[inline(never)]
    fn centroid_fired(&self, e: f64, de: f64) -> f64 {
        centroid(&self.strengths(e, de), &self.out)
    }
}

impl Default for Mamdani {
    /// Table I with singleton defuzzification: the paper's controller.
    fn default() -> Self {
        Mamdani::new(TABLE_1, Defuzz::Singleton)
    }
}

impl Flc for Mamdani {
    // Always inlined: as a call, the controller's step spilled its state around it.
    #[inline(always)]
    fn infer(&self, e: f64, de: f64) -> f64 {
        match self.defuzz {
            Defuzz::Singleton => self.singleton_fired(e, de),
            Defuzz::Centroid => self.centroid_fired(e, de),
        }
    }
}

/// Equation (5): weighted mean of the output centres by label strength; 0 if no label fires.
#[inline]
pub fn singleton(strengths: &[f64; LABELS], out: &Partition) -> f64 {
    let c = out.centres();
    let mut num = 0.0;
    let mut den = 0.0;
    for i in 0..LABELS {
        num += strengths[i] * c[i];
        den += strengths[i];
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// Exact centre of area of μ(y) = max_i min(s_i, T_i(y)) on [-1, 1]; 0 if the area is zero.
///
/// Between two neighbouring centres only two triangles are non-zero: the falling side of label k,
/// g(t) = min(s_k, 1 − t), and the rising side of label k+1, h(t) = min(s_{k+1}, t), with
/// t ∈ [0, 1] the position inside the interval. g falls and h rises, so μ = g left of their crossing
/// t* and h right of it; each is two straight pieces, integrated in closed form.
pub fn centroid(strengths: &[f64; LABELS], out: &Partition) -> f64 {
    let c = out.centres();
    let mut area = 0.0;
    let mut moment = 0.0;
    for k in 0..LABELS - 1 {
        let a = strengths[k];
        let b = strengths[k + 1];
        if a <= 0.0 && b <= 0.0 {
            continue;
        }
        let t_star = if a >= 0.5 && b >= 0.5 {
            0.5
        } else if a <= b {
            a
        } else {
            1.0 - b
        };
        let mut seg = Segments::default();
        // g on [0, t*]: flat at a until 1 − a, then the ramp 1 − t.
        let p = t_star.min(1.0 - a);
        seg.add(0.0, a, p, a);
        seg.add(p, a.min(1.0 - p), t_star, a.min(1.0 - t_star));
        // h on [t*, 1]: the ramp t until b, then flat at b.
        let q = t_star.max(b);
        seg.add(t_star, b.min(t_star), q, b.min(q));
        seg.add(q, b, 1.0, b);
        let h = c[k + 1] - c[k];
        area += h * seg.area;
        moment += h * (c[k] * seg.area + h * seg.moment);
    }
    if area > 0.0 {
        (moment / area).clamp(-1.0, 1.0)
    } else {
        0.0
    }
}

/// Running area and first moment of straight segments on the unit interval.
#[derive(Default)]
struct Segments {
    area: f64,
    moment: f64,
}

impl Segments {
    /// Adds the segment from (t0, f0) to (t1, f1); empty or reversed segments add nothing.
    #[inline]
    fn add(&mut self, t0: f64, f0: f64, t1: f64, f1: f64) {
        let dt = t1 - t0;
        if dt <= 0.0 {
            return;
        }
        self.area += 0.5 * (f0 + f1) * dt;
        self.moment += dt * (f0 * (2.0 * t0 + t1) + f1 * (t0 + 2.0 * t1)) / 6.0;
    }
}
