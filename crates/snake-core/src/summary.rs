//! The summary of a run that the paper's figures show (§VI), accumulated sample by sample
//! without allocation.

use crate::control::Path;
use crate::simulate::SampleOf;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Times at which the cross-track error is reported, s.
pub const CROSS_TRACK_CHECKPOINTS: [f64; 5] = [10.0, 20.0, 60.0, 120.0, 300.0];

/// The metrics of one closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Summary {
    /// Error threshold for the settling times, rad.
    pub angle_threshold: f64,
    /// Band around the path that counts as "on the path", m.
    pub path_band: f64,
    /// How long before the end a criterion must have held for its settling time to count, s:
    /// a run that meets it only in its last moments has not settled. A run's summary uses one
    /// gait period `2π/ω`; 0 for a [`SummaryBuilder`] not told otherwise.
    pub settling_window: f64,
    /// Time after which every joint error stays below `angle_threshold` to the end, at least
    /// `settling_window` before it, s; `None` (never) otherwise.
    pub joint_settling_time: Option<f64>,
    /// Time after which the head-angle error stays below `angle_threshold` (as
    /// `joint_settling_time`), s.
    pub head_settling_time: Option<f64>,
    /// Time after which the cross-track error stays within `path_band` (as
    /// `joint_settling_time`), s.
    pub path_settling_time: Option<f64>,
    /// First time the cross-track error was within `path_band`, s.
    pub path_entry_time: Option<f64>,
    /// RMS cross-track error over the samples from `path_entry_time` on, m.
    pub rms_cross_track_after_entry: Option<f64>,
    /// Mean speed along the path over the whole run, `(s*(end) − s*(0)) / duration`, m/s.
    pub mean_along_track_speed: f64,
    /// Open waypoint route: the along-track position of its last waypoint, m.
    pub route_length: Option<f64>,
    /// Closed path: the along-track length of one lap, m.
    pub lap_length: Option<f64>,
    /// Open waypoint route: the time the projection passed the last waypoint, s.
    pub last_waypoint_time: Option<f64>,
    /// Closed path (circle, closed route): whole laps completed from the start projection.
    pub laps: Option<u64>,
    /// `(t, e(t))` at [`CROSS_TRACK_CHECKPOINTS`]; `e` is `None` past the end of the run.
    pub cross_track_at: [(f64, Option<f64>); 5],
    /// Cross-track error at the end, m.
    pub final_cross_track: f64,
    /// Average speed along the path from `path_settling_time` to the end, m/s.
    pub forward_speed: Option<f64>,
    /// Largest `|ψ_i|` over every control evaluation of the run (not only the output
    /// samples), N m.
    pub peak_torque: f64,
    /// The robot's [`RobotParams::holding_torque`](crate::RobotParams::holding_torque), N m:
    /// the scale against which `peak_torque` is judged plausible; `None` for a
    /// [`SummaryBuilder`] not told the robot ([`SummaryBuilder::for_robot`]).
    pub holding_torque: Option<f64>,
    /// `peak_torque` exceeds `holding_torque`: the run asks for more torque than a robot of
    /// its links' mass and length plausibly has (the printed summary says so).
    pub implausible_torque: bool,
    /// The deepest penetration of a link into an obstacle at the output samples, m; `None` for
    /// a run without obstacles (a [`SummaryBuilder`] never given a contact,
    /// [`SummaryBuilder::observe_contact`]).
    pub max_penetration: Option<f64>,
    /// The output samples at which some link touched an obstacle; `None` without obstacles.
    pub samples_in_contact: Option<u64>,
    /// The largest normal force on one link (summed over its contacts) at the output samples,
    /// N; `None` without obstacles.
    pub peak_contact_force: Option<f64>,
    /// Control evaluations whose torques the torque limit clipped (0 without a limit).
    pub clipped_evaluations: u64,
    /// Every control evaluation of the run.
    pub control_evaluations: u64,
    /// Smallest and largest `φ_o`, rad.
    pub phi_o_range: (f64, f64),
    /// Time of the last sample, s.
    pub final_time: f64,
    /// Samples the summary was built from; with none, the times are `None` and the values NaN.
    pub samples: u64,
}

/// Accumulates a [`Summary`] from the samples of a run.
#[derive(Debug, Clone, Copy)]
pub struct SummaryBuilder {
    summary: Summary,
    // The last sample that violated each criterion (time), and the along-track position then.
    last_joint_violation: Option<f64>,
    last_head_violation: Option<f64>,
    last_path_violation: Option<f64>,
    along_track_at_path_entry: f64,
    initial_along_track: f64,
    initial_time: f64,
    final_along_track: f64,
    squared_cross_track: f64,
    samples_after_entry: u64,
    started: bool,
}

impl SummaryBuilder {
    /// A builder with the paper summary's thresholds: 0.01 rad for the angles, `path_band` m
    /// for the path.
    pub fn new(angle_threshold: f64, path_band: f64) -> Self {
        Self {
            summary: Summary {
                angle_threshold,
                path_band,
                settling_window: 0.0,
                joint_settling_time: None,
                head_settling_time: None,
                path_settling_time: None,
                path_entry_time: None,
                rms_cross_track_after_entry: None,
                mean_along_track_speed: f64::NAN,
                route_length: None,
                lap_length: None,
                last_waypoint_time: None,
                laps: None,
                cross_track_at: CROSS_TRACK_CHECKPOINTS.map(|t| (t, None)),
                final_cross_track: f64::NAN,
                forward_speed: None,
                peak_torque: 0.0,
                holding_torque: None,
                implausible_torque: false,
                max_penetration: None,
                samples_in_contact: None,
                peak_contact_force: None,
                clipped_evaluations: 0,
                control_evaluations: 0,
                phi_o_range: (f64::NAN, f64::NAN),
                final_time: 0.0,
                samples: 0,
            },
            last_joint_violation: None,
            last_head_violation: None,
            last_path_violation: None,
            along_track_at_path_entry: 0.0,
            initial_along_track: 0.0,
            initial_time: 0.0,
            final_along_track: 0.0,
            squared_cross_track: 0.0,
            samples_after_entry: 0,
            started: false,
        }
    }

    /// Counts a settling time only if its criterion held for at least `window` seconds before
    /// the end ([`Summary::settling_window`]).
    pub fn confirming(mut self, window: f64) -> Self {
        self.summary.settling_window = window;
        self
    }

    /// Also reports the laps of a closed `path` and the time the last waypoint of an open
    /// route was passed.
    pub fn for_path(mut self, path: &Path) -> Self {
        self.summary.route_length = path.route_end();
        self.summary.lap_length = path.lap_length();
        self
    }

    /// Also judges the peak torque against `robot`'s
    /// [`holding_torque`](crate::RobotParams::holding_torque).
    pub fn for_robot(mut self, robot: &crate::RobotParams) -> Self {
        self.summary.holding_torque = Some(robot.holding_torque());
        self
    }

    /// Takes one sample (samples must arrive in time order).
    pub fn observe<J: Dim, D: Dim>(&mut self, sample: &SampleOf<J, D>)
    where
        DefaultAllocator: Allocator<J> + Allocator<D>,
    {
        let s = &mut self.summary;
        let out = &sample.output;
        let t = sample.t;
        let frame = &out.heading.frame;
        if !self.started || out.joint_error.amax() > s.angle_threshold {
            self.last_joint_violation = Some(t);
        }
        if !self.started || libm::fabs(out.head_error) > s.angle_threshold {
            self.last_head_violation = Some(t);
        }
        let outside = libm::fabs(frame.cross_track) > s.path_band;
        if !self.started || outside {
            self.last_path_violation = Some(t);
            self.along_track_at_path_entry = frame.along_track;
        }
        if !self.started {
            self.initial_along_track = frame.along_track;
            self.initial_time = t;
        }
        if s.path_entry_time.is_none() && !outside {
            s.path_entry_time = Some(t);
        }
        if s.path_entry_time.is_some() {
            self.squared_cross_track += frame.cross_track * frame.cross_track;
            self.samples_after_entry += 1;
        }
        if let Some(end) = s.route_length
            && s.last_waypoint_time.is_none()
            && frame.along_track >= end
        {
            s.last_waypoint_time = Some(t);
        }
        self.started = true;
        for (checkpoint, value) in s.cross_track_at.iter_mut() {
            if value.is_none() && t >= *checkpoint - 1e-9 {
                *value = Some(frame.cross_track);
            }
        }
        s.peak_torque = s.peak_torque.max(sample.evaluations.peak_torque);
        s.clipped_evaluations += sample.evaluations.clipped;
        s.control_evaluations += sample.evaluations.count;
        let phi_o = sample.output.compensator.phi_o;
        // `f64::min` and `max` ignore the NaN of the empty range.
        s.phi_o_range = (s.phi_o_range.0.min(phi_o), s.phi_o_range.1.max(phi_o));
        s.samples += 1;
        s.final_cross_track = frame.cross_track;
        s.final_time = t;
        self.final_along_track = frame.along_track;
        // A criterion violated at the latest sample, or too recently, has not settled.
        let window = s.settling_window;
        let settled = |violation: Option<f64>| violation.filter(|&v| v < t && t - v >= window);
        s.joint_settling_time = settled(self.last_joint_violation);
        s.head_settling_time = settled(self.last_head_violation);
        s.path_settling_time = settled(self.last_path_violation);
    }

    /// Takes the contact with obstacles at the sample just observed: the deepest penetration
    /// `max_depth` (m, 0 without contact) and the normal force on each link `link_forces` (N).
    /// Call it for every sample of a run in a world of obstacles, for none otherwise.
    pub fn observe_contact(&mut self, max_depth: f64, link_forces: &[f64]) {
        let s = &mut self.summary;
        s.max_penetration = Some(s.max_penetration.unwrap_or(0.0).max(max_depth));
        let touching = u64::from(max_depth > 0.0);
        s.samples_in_contact = Some(s.samples_in_contact.unwrap_or(0) + touching);
        let peak = link_forces.iter().fold(0.0, |a: f64, &b| a.max(b));
        s.peak_contact_force = Some(s.peak_contact_force.unwrap_or(0.0).max(peak));
    }

    /// The summary of the samples seen so far.
    pub fn finish(&self) -> Summary {
        let mut s = self.summary;
        s.forward_speed = s.path_settling_time.map(|entry| {
            (self.final_along_track - self.along_track_at_path_entry) / (s.final_time - entry)
        });
        let travelled = self.final_along_track - self.initial_along_track;
        s.mean_along_track_speed = travelled / (s.final_time - self.initial_time);
        if self.samples_after_entry > 0 {
            s.rms_cross_track_after_entry = Some(libm::sqrt(
                self.squared_cross_track / self.samples_after_entry as f64,
            ));
        }
        s.laps = s
            .lap_length
            .map(|lap| libm::floor(travelled.max(0.0) / lap) as u64);
        s.implausible_torque = s
            .holding_torque
            .is_some_and(|holding| s.peak_torque > holding);
        s
    }
}

impl core::fmt::Display for Summary {
    /// The summary as an aligned two-column table (the paper example and the CLI print it).
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if self.samples == 0 {
            return write!(f, "no samples recorded");
        }
        fn row(
            f: &mut core::fmt::Formatter<'_>,
            label: &str,
            value: core::fmt::Arguments<'_>,
        ) -> core::fmt::Result {
            writeln!(f, "{label:<36}{value}")
        }
        let window = self.settling_window;
        let settled = |f: &mut core::fmt::Formatter<'_>,
                       label: &str,
                       t: Option<f64>,
                       bound: f64,
                       unit: &str| match t {
            Some(t) => row(f, label, format_args!("{t:.2} s (within {bound} {unit})")),
            None if window > 0.0 => row(
                f,
                label,
                format_args!("never (within {bound} {unit} for the last {window:.2} s)"),
            ),
            None => row(
                f,
                label,
                format_args!("not reached (within {bound} {unit})"),
            ),
        };
        settled(
            f,
            "joint errors settle after",
            self.joint_settling_time,
            self.angle_threshold,
            "rad",
        )?;
        settled(
            f,
            "head-angle error settles after",
            self.head_settling_time,
            self.angle_threshold,
            "rad",
        )?;
        settled(
            f,
            "on the path after",
            self.path_settling_time,
            self.path_band,
            "m",
        )?;
        match (self.path_entry_time, self.rms_cross_track_after_entry) {
            (Some(t), Some(rms)) => row(
                f,
                "first within the band at",
                format_args!("{t:.2} s, RMS cross-track error after: {rms:.4} m"),
            )?,
            _ => row(f, "first within the band at", format_args!("never"))?,
        }
        for (t, e) in self.cross_track_at {
            if let Some(e) = e {
                row(
                    f,
                    "cross-track error",
                    format_args!("{e:+.4} m at {t:.0} s"),
                )?;
            }
        }
        // The checkpoints past the end, in one line.
        if let Some(&(first, _)) = self.cross_track_at.iter().find(|(_, e)| e.is_none()) {
            row(
                f,
                "cross-track error",
                format_args!("(run ended before {first:.0} s)"),
            )?;
        }
        row(
            f,
            "cross-track error at the end",
            format_args!(
                "{:+.4} m at {:.0} s",
                self.final_cross_track, self.final_time
            ),
        )?;
        match self.forward_speed {
            Some(v) => row(
                f,
                "average forward speed on the path",
                format_args!("{:.2} cm/s", 100.0 * v),
            )?,
            None => row(
                f,
                "average forward speed on the path",
                format_args!("(path not reached)"),
            )?,
        }
        row(
            f,
            "mean speed along the path",
            format_args!("{:.2} cm/s", 100.0 * self.mean_along_track_speed),
        )?;
        match (self.route_length, self.last_waypoint_time) {
            (Some(_), Some(t)) => row(f, "last waypoint passed at", format_args!("{t:.2} s"))?,
            (Some(length), None) => row(
                f,
                "last waypoint passed at",
                format_args!("not reached ({length:.2} m along the route)"),
            )?,
            _ => {}
        }
        if let Some(laps) = self.laps {
            row(f, "laps completed", format_args!("{laps}"))?;
        }
        match self.holding_torque {
            Some(holding) if self.implausible_torque => row(
                f,
                "peak joint torque",
                format_args!(
                    "{:.4} N m: {:.1}x the {holding:.4} N m that holds half the robot out \
                     against gravity, implausible for its actuators",
                    self.peak_torque,
                    self.peak_torque / holding
                ),
            )?,
            _ => row(
                f,
                "peak joint torque",
                format_args!("{:.4} N m", self.peak_torque),
            )?,
        }
        if let (Some(depth), Some(touching), Some(force)) = (
            self.max_penetration,
            self.samples_in_contact,
            self.peak_contact_force,
        ) {
            row(
                f,
                "contact with obstacles",
                format_args!(
                    "in {touching} of {} samples, deepest {:.2} mm, peak {force:.2} N on a link",
                    self.samples,
                    1000.0 * depth
                ),
            )?;
        }
        if self.clipped_evaluations > 0 {
            row(
                f,
                "torque limit active in",
                format_args!(
                    "{} of {} control evaluations",
                    self.clipped_evaluations, self.control_evaluations
                ),
            )?;
        }
        write!(
            f,
            "{:<36}[{:+.4}, {:+.4}] rad",
            "range of phi_o", self.phi_o_range.0, self.phi_o_range.1
        )
    }
}
