//! Control surfaces of the fuzzy inference engine, for inspection and plotting.

use fuzzy_pi::{Defuzz, Flc, Mamdani, RuleBase};

pub use cellctl_runtime::config::{DefuzzName, RulesName};

/// An n × n control surface: `grid` holds the n values of e and de (−1..1 inclusive), `du[i][j]`
/// the output at de = grid[i], e = grid[j].
#[derive(Debug, Clone)]
pub struct Surface {
    /// Grid values for both axes.
    pub grid: Vec<f64>,
    /// Outputs, row-major by de.
    pub du: Vec<Vec<f64>>,
}

/// Evaluates the surface of `rules` with `defuzz` on an n × n grid (n ≥ 2).
pub fn surface(rules: RuleBase, defuzz: Defuzz, n: usize) -> Surface {
    let n = n.max(2);
    let m = Mamdani::new(rules, defuzz);
    let grid: Vec<f64> = (0..n)
        .map(|i| (2.0 * i as f64 - (n - 1) as f64) / (n - 1) as f64)
        .collect();
    let du = grid
        .iter()
        .map(|&de| grid.iter().map(|&e| m.infer(e, de)).collect())
        .collect();
    Surface { grid, du }
}

impl Surface {
    /// CSV with header `e,de,du`, one row per grid point, e varying fastest within each de.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("e,de,du\n");
        for (i, row) in self.du.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                s.push_str(&format!("{},{},{}\n", self.grid[j], self.grid[i], v));
            }
        }
        s
    }
}
