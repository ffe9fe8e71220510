//! The crate's error type: invalid input, each message naming the item, the value and what was
//! expected.

/// Everything that can be wrong with the input of this crate.
///
/// Every variant names the offending item (a link, joint, body, field or argument), the value
/// found and what was expected, so that its `Display` text can be shown to a user as is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF text could not be parsed.
    #[error("URDF could not be parsed: {0}")]
    UrdfParse(String),
    /// A file could not be read.
    #[error("file '{path}' could not be read: {message}")]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A link name that the URDF does not define.
    #[error("link '{link}' is not in the URDF (it has {available} links)")]
    UnknownLink {
        /// The name asked for.
        link: String,
        /// How many links the URDF defines.
        available: usize,
    },
    /// A link name that the chain does not contain.
    #[error("link '{link}' is not part of the chain (root '{root}')")]
    LinkNotInChain {
        /// The name asked for.
        link: String,
        /// The chain's root link.
        root: String,
    },
    /// A payload asked for on a link that belongs to the base.
    #[error(
        "link '{link}' is the root link or fixed to it, so it belongs to the base: a payload \
         there is part of the base's inertia"
    )]
    PayloadOnBase {
        /// The link.
        link: String,
    },
    /// The tip link does not hang below the root link.
    #[error("tip link '{tip}' is not below root link '{root}': no chain of joints joins them")]
    NotJoined {
        /// The root link.
        root: String,
        /// The tip link.
        tip: String,
    },
    /// A link of the URDF has two parents or the joints form a loop.
    #[error("URDF joints do not form a tree: link '{link}' {problem}")]
    NotATree {
        /// The link where the problem was found.
        link: String,
        /// What is wrong ("has two parent joints 'a' and 'b'", ...).
        problem: String,
    },
    /// A moving joint of a kind this crate does not model.
    #[error("joint '{joint}' is {kind}, expected revolute or continuous (or fixed)")]
    UnsupportedJoint {
        /// The joint name.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// Root and tip give a chain without a moving joint.
    #[error(
        "root link '{root}' and tip link '{tip}': {reason}, so the chain has no moving joint; \
         expected a tip below the root with at least one revolute or continuous joint between"
    )]
    NoJoints {
        /// The root link.
        root: String,
        /// The tip link.
        tip: String,
        /// Why ("root and tip are the same link", "only fixed joints join them").
        reason: &'static str,
    },
    /// A frozen position given for a joint that is not a moving joint below the tip.
    #[error(
        "a frozen position is given for joint '{joint}', which is not a moving joint below the \
         tip '{tip}' (only those are frozen)"
    )]
    NotFrozen {
        /// The joint named.
        joint: String,
        /// The tip link.
        tip: String,
    },
    /// A number out of its admissible range (or not finite).
    #[error("{item}: {quantity} = {value}{unit}, expected {expected}")]
    InvalidValue {
        /// The item, e.g. "joint 'left_w1'" or "payload".
        item: String,
        /// The quantity, e.g. "stiffness K".
        quantity: String,
        /// The value found.
        value: f64,
        /// Its unit with a leading space (" N·m/rad"), or empty.
        unit: &'static str,
        /// What was expected, e.g. "> 0".
        expected: &'static str,
    },
    /// A rotational inertia that no rigid body can have.
    #[error(
        "{item}: rotational inertia about the COM {reason} (principal moments {moments:?} kg·m²), \
         expected symmetric positive definite with each principal moment at most the sum of \
         the other two"
    )]
    InertiaNotPhysical {
        /// The item, e.g. "body 'left_wrist'".
        item: String,
        /// What fails: "is not symmetric", "is not positive definite", ...
        reason: &'static str,
        /// Eigenvalues of the symmetric part, ascending, kg·m².
        moments: [f64; 3],
    },
    /// A matrix that should be a rotation is not one.
    #[error(
        "{item}: rotation matrix is not orthonormal with determinant +1 (‖RᵀR − I‖ = {error:e})"
    )]
    NotARotation {
        /// The item.
        item: String,
        /// Frobenius norm of RᵀR − I (or of the determinant's distance from 1).
        error: f64,
    },
    /// A vector argument or field with the wrong number of entries.
    #[error("{what} has {len} entries, expected {expected}")]
    Length {
        /// The vector, e.g. "q" or "drives".
        what: String,
        /// Its length.
        len: usize,
        /// The length expected (usually the number of joints).
        expected: usize,
    },
    /// A joint or body index out of range, or a parent index that is not below its child's.
    #[error("{item}: index {index} is out of range, expected {expected}")]
    Index {
        /// The item holding the index.
        item: String,
        /// The index.
        index: usize,
        /// The admissible range, e.g. "< 7".
        expected: String,
    },
    /// The model has no payload but an algorithm about the payload was called.
    #[error("the model has no payload, expected one for {what}")]
    NoPayload {
        /// What needed it.
        what: &'static str,
    },
    /// A workspace built for a model with another number of joints.
    #[error("workspace was built for {workspace} joints, the model has {model}")]
    WorkspaceMismatch {
        /// Joints the workspace was sized for.
        workspace: usize,
        /// Joints of the model passed.
        model: usize,
    },
    /// Two items with the same name.
    #[error("name '{name}' is used twice ({what})")]
    DuplicateName {
        /// The name.
        name: String,
        /// What carries it ("bodies", "joints", "links").
        what: &'static str,
    },
    /// The project's model file is not valid TOML of the expected shape.
    #[error("model file: {0}")]
    ModelFile(String),
    /// A factorisation met a pivot that is not positive: the matrix is not numerically positive
    /// definite (a model whose inertias are too extreme for f64, or NaN input).
    #[error(
        "{algorithm}: {quantity} = {value:e}, expected > 0 (not numerically positive definite)"
    )]
    NotPositiveDefinite {
        /// The algorithm ("articulated-body algorithm", ...).
        algorithm: &'static str,
        /// The offending quantity ("pivot D_3", "smallest eigenvalue").
        quantity: String,
        /// Its value.
        value: f64,
    },
}
