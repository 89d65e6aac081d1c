//! Latching threshold: the smallest half-sine amplitude that latches, and
//! every latching window.
//!
//! Latching need not be monotonic in the amplitude: a stronger pulse can
//! throw the mass against the latch so hard that it is bounced back out,
//! or time its arrival differently with respect to the pulse. So the search
//! does not bisect blindly: it scans a grid of amplitudes (in parallel),
//! then refines *every* transition between a latching and a non-latching
//! grid point by bisection to the requested resolution, and reports all
//! windows. A window narrower than the scan step can be missed; the scan
//! step is part of the result so that a report can state it.

use super::error::{LatchError, Result};
use super::excitation::Excitation;
use super::model::{default_end_time_s, simulate, SimulationConfig};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Settings of a threshold search.
#[derive(Debug, Clone)]
pub struct ThresholdSearch {
    /// Model, parameters, contact law and integrator settings. The
    /// excitation, the end time, history recording and early stop are set
    /// per run.
    pub base: SimulationConfig,
    /// Half-sine duration, s.
    pub duration_s: f64,
    /// Smallest scanned amplitude, g.
    pub min_g: f64,
    /// Largest scanned amplitude, g.
    pub max_g: f64,
    /// Scan step, g.
    pub step_g: f64,
    /// Resolution of the refined edges, g.
    pub resolution_g: f64,
    /// Amplitudes simulated per refinement round (k-section with k
    /// interior points, run in parallel). `None`: one per worker thread,
    /// the fastest wall time for a single search; studies that run several
    /// searches in parallel use 1 (bisection), which needs the fewest
    /// simulations (log2 instead of k·log_(k+1) of the bracket ratio).
    /// 1 to 8.
    pub points_per_round: Option<usize>,
}

impl ThresholdSearch {
    /// Defaults: 5 g to 300 g in 5 g steps, edges refined to 0.1 g.
    pub fn new(base: SimulationConfig, duration_s: f64) -> Self {
        Self {
            base,
            duration_s,
            min_g: 5.0,
            max_g: 300.0,
            step_g: 5.0,
            resolution_g: 0.1,
            points_per_round: None,
        }
    }
}

/// A range of amplitudes that latch.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LatchWindow {
    /// Smallest latching amplitude found, g (within the resolution; equal
    /// to the scan minimum when the scan starts inside the window).
    pub from_g: f64,
    /// Largest latching amplitude found, g; `None` when still latching at
    /// the scan maximum.
    pub to_g: Option<f64>,
}

/// Result of a threshold search.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ThresholdResult {
    /// Pulse duration, s.
    pub duration_s: f64,
    /// The smallest latching amplitude, g (`None`: nothing latched).
    pub threshold_g: Option<f64>,
    /// All latching windows, in increasing amplitude.
    pub windows: Vec<LatchWindow>,
    /// Scan grid: (amplitude g, latched).
    pub scan: Vec<(f64, bool)>,
    /// Scan step, g.
    pub step_g: f64,
    /// Edge resolution, g.
    pub resolution_g: f64,
    /// Simulations run.
    pub simulations: usize,
}

fn validate(s: &ThresholdSearch) -> Result<()> {
    let bad = |name, value: f64, expected: &str| {
        Err(LatchError::InvalidParameter {
            name,
            value,
            expected: expected.into(),
        })
    };
    if !(s.duration_s.is_finite() && s.duration_s > 0.0) {
        return bad("duration_s (s)", s.duration_s, "finite and > 0");
    }
    if !(s.min_g.is_finite() && s.min_g >= 0.0) {
        return bad("min_g (g)", s.min_g, "finite and >= 0");
    }
    if !(s.max_g.is_finite() && s.max_g > s.min_g) {
        return bad("max_g (g)", s.max_g, "finite and > min_g");
    }
    if !(s.step_g.is_finite() && s.step_g > 0.0 && (s.max_g - s.min_g) / s.step_g <= 1e5) {
        return bad("step_g (g)", s.step_g, "> 0 with at most 1e5 scan points");
    }
    if !(s.resolution_g.is_finite() && s.resolution_g > 0.0 && s.resolution_g <= s.step_g) {
        return bad("resolution_g (g)", s.resolution_g, "> 0 and <= step_g");
    }
    if let Some(k) = s.points_per_round {
        if !(1..=8).contains(&k) {
            return bad(
                "points_per_round",
                k as f64,
                "1 to 8 (or None: one per thread)",
            );
        }
    }
    Ok(())
}

/// Whether a half-sine of `amplitude_g` and `duration_s` latches.
pub fn latches(base: &SimulationConfig, amplitude_g: f64, duration_s: f64) -> Result<bool> {
    let mut cfg = base.clone();
    cfg.excitation = Excitation::half_sine_g(amplitude_g, duration_s)?;
    cfg.t_end_s = default_end_time_s(&cfg.params, &cfg.excitation);
    cfg.sample_interval_s = None;
    cfg.stop_when_latched = true;
    match simulate(&cfg) {
        Ok(sim) => Ok(sim.summary.latched),
        Err(e) => Err(LatchError::SearchRun {
            amplitude_g,
            duration_s,
            source: Box::new(e),
        }),
    }
}

/// Scans and refines; see the module documentation.
pub fn find_threshold(search: &ThresholdSearch) -> Result<ThresholdResult> {
    validate(search)?;
    search.base.params.validate()?;
    let count = AtomicUsize::new(0);
    let run = |a: f64| {
        count.fetch_add(1, Ordering::Relaxed);
        latches(&search.base, a, search.duration_s)
    };
    let n = ((search.max_g - search.min_g) / search.step_g).floor() as usize;
    let mut grid: Vec<f64> = (0..=n)
        .map(|i| search.min_g + i as f64 * search.step_g)
        .collect();
    if search.max_g - grid[n] > 1e-9 * search.step_g {
        grid.push(search.max_g);
    }
    let outcomes: Vec<bool> = grid.par_iter().map(|&a| run(a)).collect::<Result<_>>()?;
    let scan: Vec<(f64, bool)> = grid.iter().copied().zip(outcomes.iter().copied()).collect();
    // Refine each transition: (lo, hi) with different outcomes.
    let brackets: Vec<(f64, f64, bool)> = scan
        .windows(2)
        .filter(|w| w[0].1 != w[1].1)
        .map(|w| (w[0].0, w[1].0, w[0].1))
        .collect();
    // k-section with k interior points per round (by default one per worker
    // thread: trisection on two cores): the new bracket is the first
    // adjacent pair whose outcomes differ.
    let k = search
        .points_per_round
        .unwrap_or_else(rayon::current_num_threads)
        .clamp(1, 8);
    let edges: Vec<(f64, f64, bool)> = brackets
        .par_iter()
        .map(
            |&(mut lo, mut hi, lo_latched)| -> Result<(f64, f64, bool)> {
                while hi - lo > search.resolution_g * (1.0 + 1e-9) {
                    let pts: Vec<f64> = (1..=k)
                        .map(|j| lo + (hi - lo) * j as f64 / (k + 1) as f64)
                        .collect();
                    let out: Vec<bool> = pts.par_iter().map(|&a| run(a)).collect::<Result<_>>()?;
                    let mut new = (lo, hi);
                    let mut prev = (lo, lo_latched);
                    for (a, o) in pts
                        .iter()
                        .copied()
                        .zip(out.iter().copied())
                        .chain(std::iter::once((hi, !lo_latched)))
                    {
                        if o != prev.1 {
                            new = (prev.0, a);
                            break;
                        }
                        prev = (a, o);
                    }
                    (lo, hi) = new;
                }
                Ok((lo, hi, lo_latched))
            },
        )
        .collect::<Result<_>>()?;
    let mut windows = Vec::new();
    let mut open: Option<f64> = if scan[0].1 { Some(scan[0].0) } else { None };
    for &(lo, hi, lo_latched) in &edges {
        if lo_latched {
            // Latched below, not above: the window closes at lo.
            let from = open.take().unwrap_or(lo);
            windows.push(LatchWindow {
                from_g: from,
                to_g: Some(lo),
            });
        } else {
            open = Some(hi);
        }
    }
    if let Some(from) = open {
        windows.push(LatchWindow {
            from_g: from,
            to_g: None,
        });
    }
    Ok(ThresholdResult {
        duration_s: search.duration_s,
        threshold_g: windows.first().map(|w| w.from_g),
        windows,
        scan,
        step_g: search.step_g,
        resolution_g: search.resolution_g,
        simulations: count.load(Ordering::Relaxed),
    })
}

/// Integrator settings used by threshold searches and sweeps: rtol 1e-7 and
/// a 1 µs maximum step. Checked against the paper's 100 ns / 1e-8 setting
/// in the test suite (same latching outcome and first-contact, passing and
/// bounce times to better than 1e-4 relative on design 2, 120 g).
pub fn search_integrator() -> super::model::IntegratorSettings {
    super::model::IntegratorSettings {
        rtol: 1e-7,
        atol_position_m: 1e-11,
        atol_velocity_m_s: 1e-7,
        initial_step_s: 0.5e-9,
        max_step_s: 1e-6,
    }
}
