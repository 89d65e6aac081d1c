//! Predicted peak memory and wall time of a design, for the local pool
//! (which designs may run side by side) and for the Slurm resources of
//! its task.
//!
//! # Model
//!
//! A design's cost is not known before it runs: `latchfem law` solves the
//! levels s = 2, 1.41, 1, 0.71, … of its mesh family (each step halves the
//! cross-section's element area) until every bound meets the tolerance,
//! and at most down to its `min_scale`. The prediction therefore
//!
//! 1. measures the coarsest level: the probe runs `law` with `min_scale`
//!    = the coarsest scale (one level: meshing, assembly, factorisation and
//!    the load sweep) in its own process, and takes that process's peak
//!    resident memory M₀ (VmHWM) and wall time T₀;
//! 2. assumes the worst case, that the design needs every level down to
//!    its `min_scale` (L levels), and grows both per level:
//!
//!    peak ≈ M₀ · g_M^(L−1),  time ≈ T₀ · Σ_{k<L} g_T^k,
//!
//!    with g_M = [`MEMORY_GROWTH_PER_LEVEL`] and g_T = [`TIME_GROWTH_PER_LEVEL`].
//!
//! The growth factors are upper envelopes of what was measured on the
//! project's machine (2026-12-18, two-core VM, faer supernodal Cholesky,
//! METIS, law levels with 6/s axial layers, so the DOFs grow 1.7-2.9x a
//! level; the last row 2026-12-23 on the AMD host with the layer law of
//! `law::design::DesignMesh::layers`, 1, 2, 3, 4 layers: the DOFs grow
//! 2.5-3.1x a level), level to level (`law.json` or `fig9.json` of each
//! run):
//!
//! | design | levels (s) | peak RSS ratios | wall-time ratios |
//! |---|---|---|---|
//! | the six designs of examples/campaign (symmetric, 5 and 10 mN) | 2 → 1.41 → 1 (→ 0.71) | 1.66-1.99, 1.91-2.64, 3.75 | 1.22-1.51, 1.48-2.04, 4.50 |
//! | r = 40 µm, a = 22.8 µm, 0.5, 5, 10 mN, two-body | 2 → … → 0.5 | 2.64, 3.59, 3.31, 3.94 | 1.65, 2.83, 3.41, 8.19 |
//! | r = 40 µm, a = 25 and 100 µm, the 8 Fig. 9 forces, two-body | 2 → 1.41 → 1 | 2.83-3.26, 3.53-3.73 | 2.67-4.18, 2.69-5.41 |
//! | r = 40 µm, a = 22.8 µm, the 8 Fig. 9 forces, two-body (`fig9 --tolerance 1e-3`) | 2 → … → 0.71 | 3.77, 3.35, 2.94 | 3.95, 3.50, 3.84 |
//!
//! The first three levels are solved at once (`law::certify`), so their
//! peaks add up instead of following one another: for the paper's design
//! at the 8 Fig. 9 forces with tangents (`law --tolerance 1e-2`, three
//! levels, 2026-12-24, AMD host) the run's peak was 685 MB against the
//! probe's 62.6 MB, 10.9× against the 16× that the model gives three
//! levels. With every level at the largest measured growth (3.94) the
//! three together could reach 1 + 3.94 + 3.94² ≈ 20.5×, above 16×: the
//! coarse levels' peaks come early and pass, and `tests/campaign.rs`
//! checks the prediction on every design it runs.
//!
//! The peak grows with the factor, nnz(L), and the time with its flops,
//! faster on the finer levels. `tests/campaign.rs` checks that every
//! design it runs stays below its predicted peak. A design that stops
//! before its `min_scale` (the usual case) uses less: the prediction is an
//! upper bound, by g_M for each level it does not need. Set `min_scale` in
//! the designs file (or `--mem` and `--time` for Slurm) to tighten it.
//! The time is that of the probe's machine: on a cluster, compute nodes
//! may be faster or slower than the login node that ran the probe.

use serde::{Deserialize, Serialize};

/// Growth of the peak resident memory from one level to the next (an
/// upper envelope of the measured 1.66-3.94; module docs). Was 2.25,
/// measured before the levels refined the axial layers too: a design of
/// examples/campaign then used 1.08 GB against 0.67 GB predicted.
pub const MEMORY_GROWTH_PER_LEVEL: f64 = 4.0;
/// Growth of the wall time of a level from one level to the next (an
/// upper envelope of the measured 1.22-8.19; module docs).
pub const TIME_GROWTH_PER_LEVEL: f64 = 8.5;

/// What the probe measured on the coarsest level.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Probe {
    /// Free DOFs of the coarsest level.
    pub free_dofs: usize,
    /// Peak resident memory of the probe process, bytes (None: not measurable).
    pub peak_rss_bytes: Option<u64>,
    /// Wall time of the probe's `law` (meshing included), s.
    pub time_s: f64,
}

/// A design's prediction (`DIR/predict/<id>.json`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Prediction {
    /// Hash of the row it was made for.
    pub row_hash: String,
    /// The probe.
    pub probe: Probe,
    /// Levels assumed (down to the row's min_scale).
    pub levels: usize,
    /// Predicted peak resident memory, bytes (None without a measured probe peak).
    pub peak_bytes: Option<u64>,
    /// Predicted wall time, s.
    pub time_s: f64,
}

/// Levels of the ladder from the coarsest scale down to `min_scale`.
pub fn levels_to(min_scale: f64) -> usize {
    (0..64)
        .take_while(|&k| crate::law::certify::ladder(k) >= min_scale * (1.0 - 1e-9))
        .count()
        .max(1)
}

/// The prediction of the model (module docs) from a probe.
pub fn predict(row_hash: &str, probe: Probe, min_scale: f64) -> Prediction {
    let levels = levels_to(min_scale);
    let peak_bytes = probe
        .peak_rss_bytes
        .map(|m| (m as f64 * MEMORY_GROWTH_PER_LEVEL.powi(levels as i32 - 1)).ceil() as u64);
    let time_s = probe.time_s
        * (0..levels)
            .map(|k| TIME_GROWTH_PER_LEVEL.powi(k as i32))
            .sum::<f64>();
    Prediction {
        row_hash: row_hash.into(),
        probe,
        levels,
        peak_bytes,
        time_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Goal: the number of levels follows the ladder 2, 1.41, 1, 0.71, 0.5,
    /// and the model multiplies as documented.
    #[test]
    fn levels_and_growth() {
        assert_eq!(levels_to(2.0), 1);
        assert_eq!(levels_to(1.0), 3);
        assert_eq!(levels_to(0.5), 5);
        let p = predict(
            "h",
            Probe {
                free_dofs: 10,
                peak_rss_bytes: Some(1000),
                time_s: 2.0,
            },
            1.0,
        );
        assert_eq!(p.levels, 3);
        let (gm, gt) = (MEMORY_GROWTH_PER_LEVEL, TIME_GROWTH_PER_LEVEL);
        assert_eq!(p.peak_bytes, Some((1000.0 * gm * gm).ceil() as u64));
        assert!((p.time_s - 2.0 * (1.0 + gt + gt * gt)).abs() < 1e-9);
    }
}
