//! What the supervisor reports: the task [`Phase`], the active guards as [`GuardFlags`], and
//! every transition and fault as an [`Event`] in a preallocated [`EventLog`].

use serde::Serialize;

/// The phase of a supervised contact task (a small state machine, [`crate::robot::Supervisor`]).
/// The numeric code (`as u8`) is what the log's `phase` column holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum Phase {
    /// Not supervised (a bare law): code 0.
    #[default]
    Unsupervised = 0,
    /// Free-space approach along the surface normal at a bounded speed, with the impedance.
    Approach = 1,
    /// Contact detected: the impedance blends into the force law (the paper's activation).
    Blend = 2,
    /// The force law tracks the path and F_des.
    Track = 3,
    /// End of the path: the force law blends back into the impedance on the surface.
    LiftOff = 4,
    /// Retreat along the normal at a bounded speed to the retreat height.
    Retreat = 5,
    /// Retreated: the impedance holds the pose above the surface.
    Done = 6,
    /// A fault: the safe command (gravity and joint damping), latched until cleared.
    Fault = 7,
}

impl Phase {
    /// The phase of a numeric code (`as u8`), if it is one.
    pub fn from_code(code: u8) -> Option<Phase> {
        const ALL: [Phase; 8] = [
            Phase::Unsupervised,
            Phase::Approach,
            Phase::Blend,
            Phase::Track,
            Phase::LiftOff,
            Phase::Retreat,
            Phase::Done,
            Phase::Fault,
        ];
        ALL.get(usize::from(code)).copied()
    }

    /// The phase's name as in the logs and events (`"approach"`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            Phase::Unsupervised => "unsupervised",
            Phase::Approach => "approach",
            Phase::Blend => "blend",
            Phase::Track => "track",
            Phase::LiftOff => "lift_off",
            Phase::Retreat => "retreat",
            Phase::Done => "done",
            Phase::Fault => "fault",
        }
    }
}

/// Why the supervisor left the task: each has a defined reaction (the safe command for an
/// input fault, a retreat for a force or contact fault).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "fault")]
pub enum Fault {
    /// q, q̇ or t not finite (safe command).
    NonFiniteState,
    /// The time did not advance, or advanced by more than `guards.stale_after` since the last
    /// tick (missed ticks, a stalled loop): safe command.
    StaleInput {
        /// Time since the last tick \[s\] (≤ 0: not advancing).
        gap: f64,
    },
    /// The force measurement was missing or rejected for longer than `ft.timeout`: retreat.
    SensorLost {
        /// For how long \[s\].
        duration: f64,
    },
    /// The contact force exceeded `guards.f_max`: retreat.
    ForceLimit {
        /// The filtered force magnitude \[N\].
        force: f64,
    },
    /// The approach reached `phases.approach_depth` past the surface without contact: retreat.
    NoContact,
    /// Contact was lost during tracking more often than `phases.max_reapproaches`: retreat.
    ContactLost,
    /// The law returned an error (e.g. a singular extended Jacobian): safe command.
    LawError,
}

impl Fault {
    /// True for the faults answered by a retreat (the state is trusted, the task is not).
    pub fn retreats(&self) -> bool {
        matches!(
            self,
            Fault::SensorLost { .. } | Fault::ForceLimit { .. } | Fault::NoContact | Fault::ContactLost
        )
    }

    /// The bit of this fault in [`GuardFlags`].
    pub fn flag(&self) -> GuardFlags {
        GuardFlags(match self {
            Fault::NonFiniteState => GuardFlags::NON_FINITE.0,
            Fault::StaleInput { .. } => GuardFlags::STALE.0,
            Fault::SensorLost { .. } => GuardFlags::SENSOR_LOST.0,
            Fault::ForceLimit { .. } => GuardFlags::FORCE_LIMIT.0,
            Fault::NoContact => GuardFlags::NO_CONTACT.0,
            Fault::ContactLost => GuardFlags::CONTACT_LOST.0,
            Fault::LawError => GuardFlags::LAW_ERROR.0,
        })
    }
}

/// The guards that acted at a tick and the faults raised so far, as bits (the log's
/// `guard_flags` column holds the number).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct GuardFlags(pub u32);

impl GuardFlags {
    /// A joint torque was clamped to its limit this tick.
    pub const TORQUE_LIMIT: GuardFlags = GuardFlags(1 << 0);
    /// A joint torque's change was clamped to the torque-rate limit this tick.
    pub const TORQUE_RATE: GuardFlags = GuardFlags(1 << 1);
    /// A joint was braked inside the margin before its position limit this tick.
    pub const POSITION_LIMIT: GuardFlags = GuardFlags(1 << 2);
    /// A joint was braked above the velocity threshold this tick.
    pub const VELOCITY_LIMIT: GuardFlags = GuardFlags(1 << 3);
    /// A force sample was rejected as a spike this tick.
    pub const SPIKE: GuardFlags = GuardFlags(1 << 4);
    /// The force measurement was missing or not finite this tick (the last good one is held).
    pub const DROPOUT: GuardFlags = GuardFlags(1 << 5);
    /// Fault raised (latched): [`Fault::NonFiniteState`].
    pub const NON_FINITE: GuardFlags = GuardFlags(1 << 8);
    /// Fault raised (latched): [`Fault::StaleInput`].
    pub const STALE: GuardFlags = GuardFlags(1 << 9);
    /// Fault raised (latched): [`Fault::SensorLost`].
    pub const SENSOR_LOST: GuardFlags = GuardFlags(1 << 10);
    /// Fault raised (latched): [`Fault::ForceLimit`].
    pub const FORCE_LIMIT: GuardFlags = GuardFlags(1 << 11);
    /// Fault raised (latched): [`Fault::NoContact`].
    pub const NO_CONTACT: GuardFlags = GuardFlags(1 << 12);
    /// Fault raised (latched): [`Fault::ContactLost`].
    pub const CONTACT_LOST: GuardFlags = GuardFlags(1 << 13);
    /// Fault raised (latched): [`Fault::LawError`].
    pub const LAW_ERROR: GuardFlags = GuardFlags(1 << 14);
    /// The bits of the per-tick guards (the rest are latched faults).
    pub const TICK_MASK: u32 = 0xff;

    /// True when every bit of `other` is set.
    pub fn contains(self, other: GuardFlags) -> bool {
        self.0 & other.0 == other.0
    }

    /// Set the bits of `other`.
    pub fn insert(&mut self, other: GuardFlags) {
        self.0 |= other.0;
    }
}

/// One entry of the supervisor's event log.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "event")]
pub enum EventKind {
    /// The phase changed.
    Phase {
        /// Left.
        from: Phase,
        /// Entered.
        to: Phase,
    },
    /// A fault was raised.
    Fault {
        /// Which.
        fault: Fault,
    },
    /// The F/T (or observer) bias was taken over `samples` samples and is being blended in.
    Tared {
        /// Samples averaged.
        samples: usize,
    },
    /// A tare was asked for in contact and skipped (it would cancel the contact force).
    TareSkipped,
    /// A new tuning or path speed was requested and is being ramped in.
    RetuneStarted,
    /// The requested tuning is reached.
    RetuneDone,
    /// A guard started acting (per-tick guards are logged when they switch on).
    GuardOn {
        /// The guard's bit.
        guard: GuardFlags,
    },
}

/// An event at robot time `t`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Event {
    /// Robot time \[s\].
    pub t: f64,
    /// What happened.
    #[serde(flatten)]
    pub kind: EventKind,
}

/// A fixed-capacity log of events, preallocated: pushing never allocates; when full, further
/// events are counted in [`EventLog::dropped`] until the owner drains it.
#[derive(Clone, Debug)]
pub struct EventLog {
    events: Vec<Event>,
    dropped: usize,
}

impl EventLog {
    /// A log that holds up to `capacity` events between drains.
    pub fn with_capacity(capacity: usize) -> Self {
        Self { events: Vec::with_capacity(capacity), dropped: 0 }
    }

    pub(crate) fn push(&mut self, t: f64, kind: EventKind) {
        if self.events.len() < self.events.capacity() {
            self.events.push(Event { t, kind });
        } else {
            self.dropped += 1;
        }
    }

    /// The events since the last [`EventLog::clear`], oldest first.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Events that did not fit since the last clear.
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    /// Forget the events (keeps the capacity).
    pub fn clear(&mut self) {
        self.events.clear();
        self.dropped = 0;
    }
}
