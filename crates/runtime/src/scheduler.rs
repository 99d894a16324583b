//! A cyclic executive: fixed-rate tasks on a base tick, run in registration order within a tick.

use crate::clock::{Clock, TickInfo};

/// Whether the run goes on after a task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Keep running.
    Continue,
    /// End the run after this tick's remaining tasks.
    Stop,
}

/// When a task runs: on ticks where `tick % period_ticks == phase`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TaskSpec {
    /// Name, for logs and the documented order.
    pub name: &'static str,
    /// Period in base ticks (≥ 1).
    pub period_ticks: u32,
    /// Offset within the period (< period).
    pub phase: u32,
}

/// A task body: plain function over the shared context, so the order and the data flow are explicit.
pub type TaskFn<C> = fn(&mut C, &TickInfo) -> Flow;

/// The executive.
pub struct Executive<C> {
    tasks: Vec<(TaskSpec, TaskFn<C>)>,
}

impl<C> Default for Executive<C> {
    fn default() -> Self {
        Executive { tasks: Vec::new() }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunEnd {
    /// Ticks executed.
    pub ticks: u64,
    /// The last tick index executed.
    pub last_tick: u64,
    /// True if a task asked to stop (false: `max_ticks` reached).
    pub stopped: bool,
}

impl<C> Executive<C> {
    /// An executive with no tasks.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a task after the existing ones. Periods must be ≥ 1 and the phase below the period.
    pub fn add(&mut self, spec: TaskSpec, f: TaskFn<C>) -> crate::Result<()> {
        if spec.period_ticks == 0 || spec.phase >= spec.period_ticks {
            return Err(crate::Error::ConfigValue {
                field: "schedule.period",
                value: format!(
                    "{}: period {} phase {}",
                    spec.name, spec.period_ticks, spec.phase
                ),
                expected: "period >= 1 tick and phase < period",
            });
        }
        self.tasks.push((spec, f));
        Ok(())
    }

    /// The tasks in execution order.
    pub fn order(&self) -> impl Iterator<Item = &TaskSpec> {
        self.tasks.iter().map(|(s, _)| s)
    }

    /// Runs until a task returns [`Flow::Stop`] or the clock reaches tick `max_ticks`. The limit is
    /// on run time (the tick index), not on ticks run: a real clock that skips late ticks still
    /// ends the run at `max_ticks × period`, however few ticks the host managed to run.
    pub fn run(&mut self, clock: &mut dyn Clock, ctx: &mut C, max_ticks: u64) -> RunEnd {
        let mut ticks = 0;
        let mut last_tick = 0;
        while ticks < max_ticks {
            let info = clock.next_tick();
            if info.tick >= max_ticks {
                break;
            }
            last_tick = info.tick;
            ticks += 1;
            let mut stop = false;
            for (spec, f) in &self.tasks {
                if info.tick % spec.period_ticks as u64 == spec.phase as u64
                    && f(ctx, &info) == Flow::Stop
                {
                    stop = true;
                }
            }
            if stop {
                return RunEnd {
                    ticks,
                    last_tick,
                    stopped: true,
                };
            }
        }
        RunEnd {
            ticks,
            last_tick,
            stopped: false,
        }
    }
}

impl<C> std::fmt::Debug for Executive<C> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Executive")
            .field("tasks", &self.tasks.len())
            .finish()
    }
}
