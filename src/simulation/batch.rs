//! Many simulations of one scenario stepped in lockstep across cores: parameter studies,
//! learning and domain randomization on the real wheel–ground models (docs/performance.md,
//! "Batches").
//!
//! Each member is a [`Stepper`] of the scenario with its own overrides (any key `--set` takes:
//! `slip.mu`, `terrain.grade`, a gain) and its own seed (the `[sensors] seed` of its noise). A
//! step copies each member's torques from one row-major array and advances every member that
//! has not failed, on a pool of threads of the batch's own; a member that fails keeps its typed
//! failure and stops alone, and [`Batch::reset`] starts it again. Members never share state, so
//! a member's results equal those of its scenario stepped alone, bit for bit, whatever the
//! thread count (`tests/batch.rs`). Stepping allocates nothing: the torques and states go
//! through buffers the members own and the caller's slices.

use super::overrides::Override;
use super::stepper::Stepper;
use super::{RunFailure, Scenario, ScenarioError};
use crate::plant::PlantKind;
use std::path::Path;
use std::sync::{Mutex, PoisonError};

/// The most members a batch may have (each holds a whole plant).
pub const MAX_MEMBERS: usize = 1 << 16;

/// What makes one member differ from the scenario.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BatchMember {
    /// Keys set on the scenario for this member, as `--set` sets them.
    pub overrides: Vec<Override>,
    /// The seed of the member's sensor noise (`[sensors] seed`); none: the scenario's. A
    /// scenario without `[sensors]` has no noise, and its members ignore the seed.
    pub seed: Option<u64>,
}

/// Why a batch cannot be made or stepped.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// A member's scenario does not load or its plant does not build.
    #[error("member {member}: {source}")]
    Member {
        /// The member's index.
        member: usize,
        /// Why (boxed: a scenario's error is large, a batch's is returned every step).
        #[source]
        source: Box<ScenarioError>,
    },
    /// No members, or more than [`MAX_MEMBERS`].
    #[error("a batch of {0} members: give 1 to {MAX_MEMBERS}")]
    Count(usize),
    /// A member's robot has other dimensions than member 0's (an override changed the robot).
    #[error(
        "member {member} has {got} {what} where member 0 has {expected}: a batch's members share \
         one robot (override its parameters, not its structure)"
    )]
    Shape {
        /// The member's index.
        member: usize,
        /// `coordinates`, `velocities` or `torques`.
        what: &'static str,
        /// The member's count.
        got: usize,
        /// Member 0's.
        expected: usize,
    },
    /// An array of the wrong length for the batch.
    #[error("{what}: {got} values where the batch needs {expected} ({members} members × {each})")]
    Size {
        /// What the array is.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The length needed.
        expected: usize,
        /// Members.
        members: usize,
        /// Values per member.
        each: usize,
    },
    /// A torque that is not finite.
    #[error("torques: member {member}'s value {index} is {value}: give finite torques")]
    NotFinite {
        /// The member.
        member: usize,
        /// The index in its row.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A member index past the batch.
    #[error("member {0} of a batch of {1}")]
    NoSuchMember(usize, usize),
    /// A seed past what a scenario file's integers hold.
    #[error(
        "member {member}: seed {seed} is beyond a scenario's integers: give a seed below 2^63"
    )]
    Seed {
        /// The member.
        member: usize,
        /// The seed.
        seed: u64,
    },
    /// [`Batch::reset_with`] on a batch not loaded from a file.
    #[error(
        "this batch was made from scenarios, not loaded from a file: reset_with needs the file"
    )]
    NotFromFile,
    /// The thread pool could not start.
    #[error("the batch's {threads} threads cannot start: {reason}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// Why.
        reason: String,
    },
}

/// A member's overrides, with its seed as `[sensors] seed` where the scenario has sensors.
/// A seed beyond what a scenario file can hold (TOML's integers) is refused.
fn member_overrides(
    index: usize,
    member: &BatchMember,
    has_sensors: bool,
) -> Result<Vec<Override>, BatchError> {
    let mut overrides = member.overrides.clone();
    if let (Some(seed), true) = (member.seed, has_sensors) {
        let value = i64::try_from(seed).map_err(|_| BatchError::Seed {
            member: index,
            seed,
        })?;
        overrides.push(Override {
            key: "sensors.seed".into(),
            value: toml::Value::Integer(value),
        });
    }
    Ok(overrides)
}

/// A batch of simulations of one scenario on one plant kind.
pub struct Batch {
    /// The scenario file the members were loaded from ([`Batch::load`]), for
    /// [`Batch::reset_with`], and whether it has `[sensors]` (a seed to set).
    source: Option<(std::path::PathBuf, bool)>,
    scenarios: Vec<Scenario>,
    members: Vec<Stepper>,
    kind: PlantKind,
    crew: Crew,
    shape: Shape,
}

/// The dimensions every member shares.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Shape {
    nq: usize,
    nv: usize,
    nu: usize,
}

impl Shape {
    /// `Ok` if `stepper`, member `member`, has this shape (member 0's), else which part differs.
    fn check(&self, member: usize, stepper: &Stepper) -> Result<(), BatchError> {
        let other = Shape::of(stepper);
        for (what, got, expected) in [
            ("coordinates", other.nq, self.nq),
            ("velocities", other.nv, self.nv),
            ("torques", other.nu, self.nu),
        ] {
            if got != expected {
                return Err(BatchError::Shape {
                    member,
                    what,
                    got,
                    expected,
                });
            }
        }
        Ok(())
    }

    fn of(s: &Stepper) -> Self {
        let sensed = s.sensed();
        Self {
            nq: sensed.q.len(),
            nv: sensed.v.len(),
            nu: sensed.nu.len(),
        }
    }
}

impl Batch {
    /// The scenario file `path` once per member, each with its overrides and seed, on
    /// `kind` plants, stepped on `threads` threads (none: one per core).
    pub fn load(
        path: impl AsRef<Path>,
        kind: PlantKind,
        members: &[BatchMember],
        threads: Option<usize>,
    ) -> Result<Self, BatchError> {
        if members.is_empty() || members.len() > MAX_MEMBERS {
            return Err(BatchError::Count(members.len()));
        }
        let path = path.as_ref();
        let load = |member: usize, overrides: &[Override]| {
            Scenario::load_overridden(path, &Default::default(), overrides)
                .map(|(s, _)| s)
                .map_err(|source| BatchError::Member {
                    member,
                    source: Box::new(source),
                })
        };
        let has_sensors = load(0, &members[0].overrides)?.config.sensors.is_some();
        let scenarios = (members.iter().enumerate())
            .map(|(i, m)| load(i, &member_overrides(i, m, has_sensors)?))
            .collect::<Result<Vec<_>, _>>()?;
        let mut batch = Self::new(scenarios, kind, threads)?;
        batch.source = Some((path.to_path_buf(), has_sensors));
        Ok(batch)
    }

    /// A batch of one member per scenario (one robot for all), on `kind` plants, stepped on
    /// `threads` threads (none: one per core).
    pub fn new(
        scenarios: Vec<Scenario>,
        kind: PlantKind,
        threads: Option<usize>,
    ) -> Result<Self, BatchError> {
        if scenarios.is_empty() || scenarios.len() > MAX_MEMBERS {
            return Err(BatchError::Count(scenarios.len()));
        }
        let threads = threads.unwrap_or_else(rayon::current_num_threads).max(1);
        let crew = Crew::new(threads)?;
        let mut built: Vec<Option<Result<Stepper, BatchError>>> = std::iter::repeat_with(|| None)
            .take(scenarios.len())
            .collect();
        crew.share(
            scenarios.iter().zip(built.iter_mut()).enumerate(),
            |(member, (s, out))| {
                *out = Some(Stepper::new(s, kind).map_err(|source| BatchError::Member {
                    member,
                    source: Box::new(source),
                }));
            },
        );
        let members = (built.into_iter())
            .map(|b| b.expect("every member is built by the crew"))
            .collect::<Result<Vec<_>, _>>()?;
        let shape = Shape::of(&members[0]);
        for (member, m) in members.iter().enumerate() {
            shape.check(member, m)?;
        }
        Ok(Self {
            source: None,
            scenarios,
            members,
            kind,
            crew,
            shape,
        })
    }

    /// The number of members.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// Whether the batch has no members (never: a batch has at least one).
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    /// The plant kind every member runs.
    pub fn kind(&self) -> PlantKind {
        self.kind
    }

    /// The threads the batch steps on.
    pub fn threads(&self) -> usize {
        self.crew.threads
    }

    /// Coordinates per member (the length of a row of `q`).
    pub fn nq(&self) -> usize {
        self.shape.nq
    }

    /// Velocities per member (a row of `v`).
    pub fn nv(&self) -> usize {
        self.shape.nv
    }

    /// Reduced coordinates per member (a row of torques and of `nu`).
    pub fn nu(&self) -> usize {
        self.shape.nu
    }

    /// Member `i`.
    pub fn member(&self, i: usize) -> Option<&Stepper> {
        self.members.get(i)
    }

    /// Member `i`'s scenario.
    pub fn scenario(&self, i: usize) -> Option<&Scenario> {
        self.scenarios.get(i)
    }

    /// Member `i`'s failure, if it stopped.
    pub fn failure(&self, i: usize) -> Option<&RunFailure> {
        self.members.get(i).and_then(Stepper::failure)
    }

    /// One control period of every member that has not failed, member `i` holding the torques
    /// `tau[i nu .. (i + 1) nu]` (row-major, `len() × nu()`). Writes whether each member is
    /// still running into `running` (`len()` values). The torques are all checked first: a
    /// wrong length or a value that is not finite steps nothing.
    pub fn step(&mut self, tau: &[f64], running: &mut [bool]) -> Result<(), BatchError> {
        let nu = self.shape.nu;
        self.check_size("torques", tau.len(), nu)?;
        self.check_size("running", running.len(), 1)?;
        if let Some((k, value)) = tau.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(BatchError::NotFinite {
                member: k / nu.max(1),
                index: k % nu.max(1),
                value: *value,
            });
        }
        let step_one = |(m, t): (&mut Stepper, &[f64]), running: &mut bool| {
            if m.failure().is_none() {
                m.torques_mut().as_mut_slice().copy_from_slice(&t[..nu]);
                // A failure is kept by the member (`Stepper::failure`).
                let _ = m.advance();
            }
            *running = m.failure().is_none();
        };
        let items = (self.members.iter_mut())
            .zip(tau.chunks(nu.max(1)))
            .zip(running.iter_mut());
        self.crew.share(items, |(m, running)| step_one(m, running));
        Ok(())
    }

    /// Every member's state now: its time into `t` (`len()`), coordinates into `q`
    /// (`len() × nq()`), velocities into `v` (`len() × nv()`) and reduced rates into `nu`
    /// (`len() × nu()`), row-major. A failed member's is its state where it stopped.
    pub fn sense_into(
        &mut self,
        t: &mut [f64],
        q: &mut [f64],
        v: &mut [f64],
        nu: &mut [f64],
    ) -> Result<(), BatchError> {
        let Shape {
            nq,
            nv,
            nu: n_reduced,
        } = self.shape;
        self.check_size("t", t.len(), 1)?;
        self.check_size("q", q.len(), nq)?;
        self.check_size("v", v.len(), nv)?;
        self.check_size("nu", nu.len(), n_reduced)?;
        let grain = self.crew.grain(self.members.len());
        let shares = (self.members.chunks_mut(grain))
            .zip(t.chunks_mut(grain))
            .zip(q.chunks_mut(grain * nq.max(1)))
            .zip(v.chunks_mut(grain * nv.max(1)))
            .zip(nu.chunks_mut(grain * n_reduced.max(1)));
        self.crew.share(shares, |((((members, t), q), v), nu)| {
            let rows = (members.iter_mut().zip(t))
                .zip(q.chunks_mut(nq.max(1)))
                .zip(v.chunks_mut(nv.max(1)))
                .zip(nu.chunks_mut(n_reduced.max(1)));
            for ((((m, t), q), v), nu) in rows {
                m.refresh();
                let s = m.sensed();
                *t = s.time;
                q[..nq].copy_from_slice(s.q.as_slice());
                v[..nv].copy_from_slice(s.v.as_slice());
                nu[..n_reduced].copy_from_slice(s.nu.as_slice());
            }
        });
        Ok(())
    }

    /// Starts member `i` again from its scenario's initial state (its failure cleared).
    pub fn reset(&mut self, i: usize) -> Result<(), BatchError> {
        let n = self.members.len();
        let scenario = self
            .scenarios
            .get(i)
            .ok_or(BatchError::NoSuchMember(i, n))?;
        self.members[i] =
            Stepper::new(scenario, self.kind).map_err(|source| BatchError::Member {
                member: i,
                source: Box::new(source),
            })?;
        Ok(())
    }

    /// Starts member `i` again as `member` says: the scenario file loaded again with its
    /// overrides and seed (domain randomization between episodes). Only for a batch made by
    /// [`Batch::load`]; the robot's dimensions must stay member 0's.
    pub fn reset_with(&mut self, i: usize, member: &BatchMember) -> Result<(), BatchError> {
        let n = self.members.len();
        if i >= n {
            return Err(BatchError::NoSuchMember(i, n));
        }
        let Some((path, has_sensors)) = &self.source else {
            return Err(BatchError::NotFromFile);
        };
        let wrap = |source| BatchError::Member {
            member: i,
            source: Box::new(source),
        };
        let overrides = member_overrides(i, member, *has_sensors)?;
        let (scenario, _) =
            Scenario::load_overridden(path, &Default::default(), &overrides).map_err(wrap)?;
        let stepper = Stepper::new(&scenario, self.kind).map_err(wrap)?;
        self.shape.check(i, &stepper)?;
        self.scenarios[i] = scenario;
        self.members[i] = stepper;
        Ok(())
    }

    /// Every member's end-effector position now, into `out` (`len() × 3`, row-major; NaN for
    /// a robot without an arm).
    pub fn end_effectors_into(&mut self, out: &mut [f64]) -> Result<(), BatchError> {
        self.check_size("end effectors", out.len(), 3)?;
        let grain = self.crew.grain(self.members.len());
        let shares = (self.members.chunks_mut(grain)).zip(out.chunks_mut(3 * grain));
        self.crew.share(shares, |(members, out)| {
            for (m, row) in members.iter_mut().zip(out.chunks_mut(3)) {
                let p = m.plant_mut().end_effector_position();
                row.copy_from_slice(&p.map_or([f64::NAN; 3], |p| [p.x, p.y, p.z]));
            }
        });
        Ok(())
    }

    /// The largest |τ| each reduced coordinate may take (the scenario's `torque_limit`, else
    /// the URDF's effort limits; infinite: none), as member 0's run checks them.
    pub fn torque_limits(&self) -> Vec<f64> {
        let limits = self.members[0].config().torque_limits.as_ref();
        limits.map_or_else(|| vec![f64::INFINITY; self.shape.nu], |l| l.limits.clone())
    }

    fn check_size(&self, what: &'static str, got: usize, each: usize) -> Result<(), BatchError> {
        let members = self.members.len();
        let expected = members * each;
        if got == expected {
            Ok(())
        } else {
            Err(BatchError::Size {
                what,
                got,
                expected,
                members,
                each,
            })
        }
    }
}

/// The threads that step a batch: the calling thread and `threads − 1` workers of a rayon pool
/// of the batch's own, sharing out one list of work items (docs/performance.md, "Batches").
///
/// Every thread takes the next item from the shared list when it is done with its last
/// (self-scheduling), so a core that runs slower (a shared machine's neighbour, a member
/// that brakes at a limit) takes fewer items instead of holding the others up; the calling
/// thread works too, so a step wakes the workers once and hands nothing back. Items are
/// disjoint shares of the members, so which thread steps a member never changes its result.
struct Crew {
    /// The workers beside the calling thread (none for one thread).
    pool: Option<rayon::ThreadPool>,
    threads: usize,
}

impl Crew {
    fn new(threads: usize) -> Result<Self, BatchError> {
        let pool = (threads > 1)
            .then(|| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads - 1)
                    .thread_name(|i| format!("mobman-batch-{i}"))
                    .build()
                    .map_err(|e| BatchError::Threads {
                        threads,
                        reason: e.to_string(),
                    })
            })
            .transpose()?;
        Ok(Self { pool, threads })
    }

    /// The members in one work item of a cheap per-member task (sensing, copying): about four
    /// items a thread, so that the lock is taken a few times a call. A step shares out one
    /// member an item instead: a member-step costs microseconds, the lock tens of nanoseconds,
    /// and the finest items balance the threads best (measured: docs/performance.md).
    fn grain(&self, members: usize) -> usize {
        if self.threads == 1 {
            members.max(1)
        } else {
            members.div_ceil(4 * self.threads).max(1)
        }
    }

    /// Runs `work` on every item of `items`, on every thread of the crew, and returns when all
    /// are done. The list is shared behind a lock that is held only to take the next item.
    fn share<I>(&self, items: I, work: impl Fn(I::Item) + Sync)
    where
        I: Iterator + Send,
    {
        let Some(pool) = &self.pool else {
            items.for_each(work);
            return;
        };
        let items = Mutex::new(items);
        let drain = || loop {
            // A poisoned lock means a worker panicked while taking an item: the iterator
            // itself is intact, and the panic reaches the caller through the scope.
            let next = items.lock().unwrap_or_else(PoisonError::into_inner).next();
            match next {
                Some(item) => work(item),
                None => break,
            }
        };
        pool.in_place_scope(|scope| {
            for _ in 1..self.threads {
                scope.spawn(|_| drain());
            }
            drain();
        });
    }
}
