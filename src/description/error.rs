//! Errors raised while loading and checking a robot description.

use thiserror::Error;

/// Everything that can be wrong with a robot description. Each message names the file, the
/// element and what to do about it.
#[derive(Debug, Error)]
pub enum DescriptionError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {source}")]
    Io {
        /// The file.
        file: String,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A `.xacro` file was given and the `xacro` tool is not installed.
    #[error(
        "{file}: a xacro file, which mobman expands with the `xacro` tool, and `{program}` is not \
         installed: `pip install xacro` (the registry's xacro package), or source a ROS \
         installation, or expand it yourself (`xacro {file} > robot.urdf`) and load robot.urdf"
    )]
    XacroMissing {
        /// The file.
        file: String,
        /// The program looked for.
        program: String,
    },
    /// `xacro` could not expand the file.
    #[error("{file}: could not expand it with xacro: {message}")]
    XacroFailed {
        /// The file.
        file: String,
        /// What xacro said, or what is wrong with its arguments.
        message: String,
    },
    /// The XML is malformed or is not a URDF.
    #[error(
        "{file}: malformed URDF: {message} (the file must be one complete XML <robot> element)"
    )]
    Malformed {
        /// The file.
        file: String,
        /// What the parser said.
        message: String,
    },
    /// A joint names a link that is not defined.
    #[error(
        "{file}: joint '{joint}' names {role} link '{link}', which is not defined; add \
         <link name=\"{link}\"/> or correct the joint's <{role} link=\"...\"/>"
    )]
    MissingLink {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// Two links or two joints have the same name.
    #[error("{file}: {element} name '{name}' is used twice; names must be unique")]
    DuplicateName {
        /// The file.
        file: String,
        /// `link` or `joint`.
        element: &'static str,
        /// The duplicated name.
        name: String,
    },
    /// A link is the child of more than one joint.
    #[error(
        "{file}: link '{link}' is the child of joints '{first}' and '{second}'; a URDF must be a \
         tree (closed chains are not supported)"
    )]
    TwoParents {
        /// The file.
        file: String,
        /// The link.
        link: String,
        /// First joint.
        first: String,
        /// Second joint.
        second: String,
    },
    /// The joints form a cycle.
    #[error("{file}: the joints form a cycle through links {links}; a URDF must be a tree")]
    Cycle {
        /// The file.
        file: String,
        /// The links on the cycle.
        links: String,
    },
    /// There is not exactly one root link.
    #[error("{file}: {message}")]
    Root {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A moving body has a mass that is not positive.
    #[error(
        "{file}: link '{link}' moves (joint '{joint}') but its mass, with every link fixed to it, is \
         {mass} kg; give it an <inertial> with <mass value> > 0, or let mobman add a small one \
         (--repair-inertia, or repair_inertia = true in the sidecar's [roles])"
    )]
    NonPositiveMass {
        /// The file.
        file: String,
        /// The link.
        link: String,
        /// The joint that moves it.
        joint: String,
        /// The mass found.
        mass: f64,
    },
    /// A link has a negative mass.
    #[error(
        "{file}: link '{link}' has a negative mass, {mass} kg; give its <inertial> a <mass value> \
         ≥ 0 (0 only for a link fixed to another that carries the mass)"
    )]
    NegativeMass {
        /// The file.
        file: String,
        /// The link.
        link: String,
        /// The mass found.
        mass: f64,
    },
    /// A link has an inertia tensor that is not physical.
    #[error(
        "{file}: link '{link}': non-physical inertia: {reason}. Give the link's <inertia> the \
         tensor of its real geometry (about its centre of mass, in the <inertial> frame), or let \
         mobman make the smallest change that makes it physical (--repair-inertia, or \
         repair_inertia = true in the sidecar's [roles])"
    )]
    NonPhysicalInertia {
        /// The file.
        file: String,
        /// The link.
        link: String,
        /// Why it is not physical, and the values.
        reason: String,
    },
    /// A number in the file is not finite.
    #[error("{file}: {element}: the value {value} is not a finite number")]
    NotFinite {
        /// The file.
        file: String,
        /// Where.
        element: String,
        /// The value.
        value: f64,
    },
    /// A joint type mobman does not support.
    #[error(
        "{file}: joint '{joint}' has type '{kind}', which mobman does not support inside the tree \
         (supported: revolute, continuous, prismatic, fixed); the platform's planar motion is \
         modelled by mobman itself, so remove the joint or make it fixed"
    )]
    UnsupportedJoint {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A joint axis is zero.
    #[error("{file}: joint '{joint}' has a zero <axis xyz>; give a non-zero direction")]
    ZeroAxis {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
    },
    /// A mimic joint names an unknown or unusable master.
    #[error("{file}: joint '{joint}' mimics '{master}': {reason}")]
    BadMimic {
        /// The file.
        file: String,
        /// The mimic joint.
        joint: String,
        /// The joint it mimics.
        master: String,
        /// What is wrong.
        reason: String,
    },
    /// No pair of driven wheels was found.
    #[error(
        "{file}: no pair of driven wheels found: {detail}. A driven wheel is a continuous joint on \
         the platform with a horizontal axis and a cylinder, sphere or mesh collision; name the \
         right_wheel and left_wheel roles (in {sidecar}, a scenario's [robot.roles], or on the \
         command line)"
    )]
    NoWheelPair {
        /// The file.
        file: String,
        /// What was found instead.
        detail: String,
        /// The sidecar file that could name the roles.
        sidecar: String,
    },
    /// Several pairs of driven wheels qualify.
    #[error(
        "{file}: several pairs of joints could be the driven wheels ({pairs}); name the pair as \
         the right_wheel and left_wheel roles (in {sidecar}, a scenario's [robot.roles], or on \
         the command line)"
    )]
    SeveralWheelPairs {
        /// The file.
        file: String,
        /// The candidate pairs.
        pairs: String,
        /// The sidecar file that could name the roles.
        sidecar: String,
    },
    /// The two wheels are not on one axle.
    #[error("{file}: wheels '{right}' and '{left}' are not coaxial: {detail}")]
    WheelsNotCoaxial {
        /// The file.
        file: String,
        /// Right wheel joint.
        right: String,
        /// Left wheel joint.
        left: String,
        /// How they differ.
        detail: String,
    },
    /// A wheel named or found is not usable as a driven wheel.
    #[error("{file}: joint '{joint}' cannot be a driven wheel: {reason}")]
    BadWheel {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
        /// Why.
        reason: String,
    },
    /// A role names a joint or link that does not exist.
    #[error("{origin} names {element} '{name}', which {file} does not define{hint}")]
    UnknownName {
        /// The URDF.
        file: String,
        /// Where the name came from and for which role (a flag, or the sidecar file and key).
        origin: String,
        /// `joint` or `link`.
        element: &'static str,
        /// The name.
        name: String,
        /// A close match, if any.
        hint: String,
    },
    /// The arm cannot be determined.
    #[error(
        "{file}: {detail}; name the end_effector role (in {sidecar}, a scenario's [robot.roles], \
         or on the command line)"
    )]
    AmbiguousArm {
        /// The file.
        file: String,
        /// Why.
        detail: String,
        /// The sidecar file that could name the roles.
        sidecar: String,
    },
    /// A declared support is not usable.
    #[error("{origin}: the support on link '{link}' {reason}")]
    BadSupport {
        /// Where it was declared.
        origin: String,
        /// Its link.
        link: String,
        /// Why, and what to give instead.
        reason: String,
    },
    /// The sidecar TOML file is malformed.
    #[error("{file}: {message}")]
    Sidecar {
        /// The sidecar file.
        file: String,
        /// What is wrong, with line and column.
        message: String,
    },
}
