//! The timing overlay's statistics, computed here once for both apps: a rolling window of the
//! last frames that stepped (force / integrate / total ms per step), their mean, extremes and
//! percentiles, steps/s, the real-time factor, FPS, and the total-ms history for the plot.
//!
//! Percentiles are nearest-rank: the p-th percentile of n sorted values is the
//! ceil(p/100 · n)-th of them (the first for p = 0). Every figure the overlay shows is then a
//! frame that happened, and a single slow frame in a window of 120 shows as the maximum but
//! not as the p95 (rank 114), which is what a "typical worst frame" should read.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard};

use crate::error::guarded_or;
use crate::{HookeError, Result, StepReport};

/// Frames in the overlay's window by default: two seconds at 60 Hz.
pub const DEFAULT_TIMING_WINDOW: u32 = 120;

/// [`DEFAULT_TIMING_WINDOW`], for the apps' default arguments.
#[uniffi::export]
pub fn default_timing_window() -> u32 {
    DEFAULT_TIMING_WINDOW
}

/// Mean, extremes and percentiles of one timing over the window.
#[derive(Clone, Copy, Debug, PartialEq, uniffi::Record)]
pub struct TimingSummary {
    pub count: u32,
    pub mean: f64,
    pub min: f64,
    pub max: f64,
    /// Median, nearest-rank (the lower middle value for an even count).
    pub p50: f64,
    /// 95th percentile, nearest-rank.
    pub p95: f64,
}

/// The nearest-rank `p`-th percentile (0..=100) of ascending `sorted`; None when empty or `p`
/// is outside 0..=100.
pub fn nearest_rank(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() || !(0.0..=100.0).contains(&p) {
        return None;
    }
    let n = sorted.len();
    let rank = ((p / 100.0 * n as f64).ceil() as usize).clamp(1, n);
    Some(sorted[rank - 1])
}

/// The summary of `values`; None when empty. NaNs sort last (total order), so they show.
pub fn summarize(values: &[f64]) -> Option<TimingSummary> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    Some(TimingSummary {
        count: values.len() as u32,
        mean: values.iter().sum::<f64>() / values.len() as f64,
        min: sorted[0],
        max: sorted[sorted.len() - 1],
        p50: nearest_rank(&sorted, 50.0)?,
        p95: nearest_rank(&sorted, 95.0)?,
    })
}

/// The summary of `values` (see the module's percentile definition); null when empty.
#[uniffi::export]
pub fn timing_summary(values: Vec<f64>) -> Option<TimingSummary> {
    guarded_or("timing_summary", None, || summarize(&values))
}

/// The nearest-rank `p`-th percentile (0..=100) of `values` (any order); null when empty or
/// `p` is out of range.
#[uniffi::export]
pub fn timing_percentile(values: Vec<f64>, p: f64) -> Option<f64> {
    guarded_or("timing_percentile", None, || {
        let mut sorted = values;
        sorted.sort_by(f64::total_cmp);
        nearest_rank(&sorted, p)
    })
}

/// One frame's timings: one `Simulation.step` call's `StepReport`, and the renderer's time.
#[derive(Clone, Copy, Debug, PartialEq, uniffi::Record)]
pub struct FrameTiming {
    /// Steps the frame took (0: it still counts for FPS, but adds no timing).
    pub steps: u64,
    /// Per-step means over the frame, ms.
    pub force_ms: f64,
    pub integrate_ms: f64,
    pub total_ms: f64,
    /// The time step, s; null when unknown (the real-time factor is then unknown too).
    pub dt: Option<f64>,
    /// The renderer's submit time for the frame, ms, when it drew.
    pub render_ms: Option<f64>,
}

impl FrameTiming {
    /// The frame one `Simulation.step` call made (it did not draw).
    pub fn of_step(report: &StepReport) -> Self {
        FrameTiming {
            steps: u64::from(report.steps),
            force_ms: report.force_ms,
            integrate_ms: report.integrate_ms,
            total_ms: report.total_ms,
            dt: Some(report.dt),
            render_ms: None,
        }
    }
}

/// What the overlay shows: the window's figures now.
#[derive(Clone, Debug, PartialEq, uniffi::Record)]
pub struct TimingSnapshot {
    /// The window's capacity, frames.
    pub window: u32,
    /// Frames seen in the window (stepping or not).
    pub frames: u32,
    /// Steps in the window's frames.
    pub steps: u64,
    /// Steps since the last clear.
    pub total_steps: u64,
    /// Spring forces, ms per step.
    pub force: TimingSummary,
    /// Integrator updates, ms per step.
    pub integrate: TimingSummary,
    /// Whole step (wall time), ms per step.
    pub total: TimingSummary,
    /// Each frame's own steps/s (1000 / its total ms per step).
    pub step_rate: TimingSummary,
    /// The renderer's submit time per drawn frame; null when no frame in the window drew.
    pub render: Option<TimingSummary>,
    /// Steps per second of stepping time over the window: steps / Σ(steps × total ms).
    pub steps_per_second: f64,
    /// Simulated seconds per second of stepping time (Σ steps × dt over Σ steps × total ms):
    /// 1 or more keeps up with real time. Null when a frame's dt was unknown or no time passed.
    pub realtime_factor: Option<f64>,
    /// Frames per wall-clock second: frames minus one over the time they span; null until two
    /// frames at different times.
    pub fps: Option<f64>,
    /// Total ms per step of the window's stepping frames, oldest first: the plot's data.
    pub history: Vec<f64>,
}

#[derive(Clone, Debug, Default)]
struct Frames {
    force: VecDeque<f64>,
    integrate: VecDeque<f64>,
    total: VecDeque<f64>,
    steps: VecDeque<u64>,
    /// Steps × dt per stepping frame (NaN when dt was unknown).
    simulated: VecDeque<f64>,
    render: VecDeque<f64>,
    /// Wall-clock times of every frame, s.
    times: VecDeque<f64>,
    total_steps: u64,
}

fn push<T>(q: &mut VecDeque<T>, cap: usize, v: T) {
    if q.len() == cap {
        q.pop_front();
    }
    q.push_back(v);
}

impl Frames {
    fn record(&mut self, cap: usize, f: &FrameTiming, at_seconds: f64) {
        push(&mut self.times, cap, at_seconds);
        if let Some(r) = f.render_ms {
            push(&mut self.render, cap, r);
        }
        if f.steps == 0 {
            return;
        }
        self.total_steps = self.total_steps.saturating_add(f.steps);
        push(&mut self.force, cap, f.force_ms);
        push(&mut self.integrate, cap, f.integrate_ms);
        push(&mut self.total, cap, f.total_ms);
        push(&mut self.steps, cap, f.steps);
        push(&mut self.simulated, cap, f.steps as f64 * f.dt.unwrap_or(f64::NAN));
    }

    fn record_render(&mut self, cap: usize, render_ms: f64) {
        push(&mut self.render, cap, render_ms);
    }

    fn snapshot(&self, window: u32) -> Option<TimingSnapshot> {
        let v = |q: &VecDeque<f64>| q.iter().copied().collect::<Vec<f64>>();
        let totals = v(&self.total);
        let total = summarize(&totals)?;
        let steps: u64 = self.steps.iter().sum();
        let step_ms: f64 = self.steps.iter().zip(&totals).map(|(&s, &t)| s as f64 * t).sum();
        let simulated: f64 = self.simulated.iter().sum();
        let rates: Vec<f64> = totals.iter().map(|&t| if t > 0.0 { 1000.0 / t } else { f64::INFINITY }).collect();
        let span = match (self.times.front(), self.times.back()) {
            (Some(a), Some(b)) if self.times.len() >= 2 => b - a,
            _ => 0.0,
        };
        Some(TimingSnapshot {
            window,
            frames: self.times.len() as u32,
            steps,
            total_steps: self.total_steps,
            force: summarize(&v(&self.force))?,
            integrate: summarize(&v(&self.integrate))?,
            total,
            step_rate: summarize(&rates)?,
            render: summarize(&v(&self.render)),
            steps_per_second: if step_ms > 0.0 { steps as f64 * 1000.0 / step_ms } else { 0.0 },
            realtime_factor: (step_ms > 0.0 && simulated.is_finite()).then(|| simulated * 1000.0 / step_ms),
            fps: (span > 0.0).then(|| (self.times.len() - 1) as f64 / span),
            history: totals,
        })
    }
}

/// The rolling window of the frames a simulation steps. It locks internally, so the stepping
/// thread may record while the UI thread takes snapshots.
#[derive(Debug, uniffi::Object)]
pub struct TimingWindow {
    window: u32,
    frames: Mutex<Frames>,
}

impl TimingWindow {
    fn lock(&self) -> MutexGuard<'_, Frames> {
        // A panic while recording leaves plain numbers behind: still usable.
        self.frames.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Records the frame `report`'s step call made, ended at `at_seconds`
    /// (`Simulation::advance`, which catches panics around it).
    pub(crate) fn record_step(&self, report: &StepReport, at_seconds: f64) {
        self.lock().record(self.window as usize, &FrameTiming::of_step(report), at_seconds);
    }
}

#[uniffi::export]
impl TimingWindow {
    /// A window of the last `window` frames (at least 2, for an FPS).
    ///
    /// # Errors
    /// `InvalidConfig` for a window under 2 frames.
    #[uniffi::constructor]
    pub fn new(window: u32) -> Result<Arc<Self>> {
        if window < 2 {
            return Err(HookeError::invalid(format!("timing window {window}: at least 2 frames")));
        }
        Ok(Arc::new(TimingWindow { window, frames: Mutex::new(Frames::default()) }))
    }

    /// The window's capacity, frames.
    pub fn window(&self) -> u32 {
        self.window
    }

    /// Records one frame that ended at `at_seconds` (any monotonic clock, s).
    pub fn record(&self, frame: FrameTiming, at_seconds: f64) {
        guarded_or("TimingWindow::record", (), || self.lock().record(self.window as usize, &frame, at_seconds))
    }

    /// Records the renderer's submit time of one drawn frame, ms, on its own:
    /// for frames stepped by `Simulation.advance`, which records no draw.
    pub fn record_render(&self, render_ms: f64) {
        guarded_or("TimingWindow::record_render", (), || self.lock().record_render(self.window as usize, render_ms))
    }

    /// Forgets every frame (a new scene, a reset).
    pub fn clear(&self) {
        guarded_or("TimingWindow::clear", (), || *self.lock() = Frames::default())
    }

    /// The figures now; null before the first frame that took a step.
    pub fn snapshot(&self) -> Option<TimingSnapshot> {
        guarded_or("TimingWindow::snapshot", None, || self.lock().snapshot(self.window))
    }

    /// An independent copy (for value types that copy on write).
    pub fn copy(&self) -> Arc<TimingWindow> {
        let frames = guarded_or("TimingWindow::copy", Frames::default(), || self.lock().clone());
        Arc::new(TimingWindow { window: self.window, frames: Mutex::new(frames) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(total_ms: f64, steps: u64, dt: Option<f64>) -> FrameTiming {
        FrameTiming { steps, force_ms: total_ms / 2.0, integrate_ms: total_ms / 4.0, total_ms, dt, render_ms: None }
    }

    #[test]
    fn nearest_rank_picks_a_value() {
        let v: Vec<f64> = (1..=20).map(f64::from).collect();
        assert_eq!(nearest_rank(&v, 95.0), Some(19.0));
        assert_eq!(nearest_rank(&v, 100.0), Some(20.0));
        assert_eq!(nearest_rank(&v, 0.0), Some(1.0));
        assert_eq!(nearest_rank(&v, 50.0), Some(10.0));
        assert_eq!(nearest_rank(&v, 101.0), None);
        assert_eq!(nearest_rank(&[], 50.0), None);
        assert_eq!(timing_percentile(vec![3.0, 1.0, 2.0], 50.0), Some(2.0));
    }

    #[test]
    fn the_window_keeps_the_last_frames() {
        let w = TimingWindow::new(3).unwrap();
        assert_eq!(w.snapshot(), None);
        for (i, ms) in [1.0, 2.0, 3.0, 4.0].into_iter().enumerate() {
            w.record(frame(ms, 2, Some(1e-3)), i as f64 * 0.5);
        }
        let s = w.snapshot().unwrap();
        assert_eq!(s.history, [2.0, 3.0, 4.0]);
        assert_eq!(s.total.mean, 3.0);
        assert_eq!(s.total.p95, 4.0);
        assert_eq!(s.steps, 6);
        assert_eq!(s.total_steps, 8);
        assert_eq!(s.frames, 3);
        assert_eq!(s.fps, Some(2.0));
        // 6 steps over 2 × (2 + 3 + 4) ms = 18 ms of stepping; 6 ms simulated.
        assert!((s.steps_per_second - 6000.0 / 18.0).abs() < 1e-9);
        assert!((s.realtime_factor.unwrap() - 6.0 / 18.0).abs() < 1e-12);
    }

    #[test]
    fn idle_frames_count_for_fps_only_and_unknown_dt_leaves_no_factor() {
        let w = TimingWindow::new(4).unwrap();
        w.record(frame(0.0, 0, None), 0.0);
        assert_eq!(w.snapshot(), None);
        w.record(frame(2.0, 1, None), 0.25);
        let s = w.snapshot().unwrap();
        assert_eq!((s.frames, s.steps, s.fps), (2, 1, Some(4.0)));
        assert_eq!(s.realtime_factor, None);
        let copy = w.copy();
        w.clear();
        assert_eq!(w.snapshot(), None);
        assert_eq!(copy.snapshot().unwrap().steps, 1);
        assert!(matches!(TimingWindow::new(1), Err(HookeError::InvalidConfig { .. })));
    }
}
