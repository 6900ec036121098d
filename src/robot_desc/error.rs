//! The URDF reader's errors: each names the file, the element and what is allowed.

use std::path::PathBuf;

/// A position in the URDF text, 1-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TextLoc {
    /// Line, 1-based.
    pub line: u32,
    /// Column, 1-based.
    pub column: u32,
}

impl std::fmt::Display for TextLoc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// Why a collision mesh cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum MeshProblem {
    /// The file cannot be opened or read.
    #[error("cannot be read: {0}")]
    Io(#[source] std::io::Error),
    /// Not an STL file (by extension).
    #[error("is a `{extension}` file; collision meshes must be STL (binary or ASCII)")]
    Format {
        /// The extension found (lower case, or empty).
        extension: String,
    },
    /// Larger than the reader's byte budget.
    #[error("is {size_bytes} bytes; at most {max_bytes} bytes are read")]
    TooLarge {
        /// File size.
        size_bytes: u64,
        /// The budget.
        max_bytes: u64,
    },
    /// More triangles than the reader's budget.
    #[error("has {triangles} triangles; at most {max_triangles} are read")]
    TooManyTriangles {
        /// Triangles in the file (as far as counted).
        triangles: u64,
        /// The budget.
        max_triangles: u64,
    },
    /// Neither a consistent binary STL nor an ASCII one.
    #[error("is not a valid STL file: {reason}")]
    Malformed {
        /// What is wrong.
        reason: String,
    },
    /// No triangle in the file.
    #[error("has no triangles; at least one is needed")]
    Empty,
    /// A vertex coordinate is NaN or infinite.
    #[error("has a non-finite vertex coordinate")]
    NotFinite,
}

/// Something in a URDF that the reader cannot accept.
#[derive(Debug, thiserror::Error)]
pub enum UrdfError {
    /// The URDF file cannot be read.
    #[error("{}: cannot read the URDF: {source}", file.display())]
    Read {
        /// The URDF file.
        file: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is larger than a URDF is allowed to be.
    #[error("{}: {size_bytes} bytes; a URDF of at most {max_bytes} bytes is read", file.display())]
    TooLarge {
        /// The URDF file.
        file: PathBuf,
        /// Its size.
        size_bytes: u64,
        /// The limit.
        max_bytes: u64,
    },
    /// Not well-formed XML.
    #[error("{}:{at}: malformed XML: {message}", file.display())]
    Xml {
        /// The URDF file.
        file: PathBuf,
        /// Where.
        at: TextLoc,
        /// The XML parser's message.
        message: String,
    },
    /// The root element is not `<robot>`.
    #[error("{}:{at}: the root element is <{found}>; a URDF's root element is <robot>", file.display())]
    NotRobot {
        /// The URDF file.
        file: PathBuf,
        /// Where.
        at: TextLoc,
        /// The tag found.
        found: String,
    },
    /// A required attribute is missing.
    #[error("{}:{at}: {element}: missing attribute `{attribute}`; {allowed}", file.display())]
    MissingAttribute {
        /// The URDF file.
        file: PathBuf,
        /// Where.
        at: TextLoc,
        /// The element, e.g. "joint `shoulder_pan_joint` <limit>".
        element: String,
        /// The attribute.
        attribute: &'static str,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A required child element is missing.
    #[error("{}:{at}: {element}: missing <{child}>; {allowed}", file.display())]
    MissingElement {
        /// The URDF file.
        file: PathBuf,
        /// Where.
        at: TextLoc,
        /// The element.
        element: String,
        /// The child tag.
        child: &'static str,
        /// What is allowed.
        allowed: &'static str,
    },
    /// An attribute's value cannot be used.
    #[error("{}:{at}: {element}: `{attribute}` = \"{value}\" is not allowed; allowed: {allowed}", file.display())]
    BadValue {
        /// The URDF file.
        file: PathBuf,
        /// Where.
        at: TextLoc,
        /// The element.
        element: String,
        /// The attribute.
        attribute: &'static str,
        /// The value found.
        value: String,
        /// What is allowed.
        allowed: &'static str,
    },
    /// Two links or two joints share a name.
    #[error("{}:{at}: {kind} `{name}` is defined again (first at line {first_line}); names must be unique", file.display())]
    Duplicate {
        /// The URDF file.
        file: PathBuf,
        /// Where the second one is.
        at: TextLoc,
        /// `link` or `joint`.
        kind: &'static str,
        /// The name.
        name: String,
        /// Line of the first one.
        first_line: u32,
    },
    /// A joint names a link that does not exist.
    #[error("{}:{at}: joint `{joint}`: {role} link `{link}` is not defined; allowed: one of the URDF's links{}", file.display(), suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default())]
    UnknownLink {
        /// The URDF file.
        file: PathBuf,
        /// Where the joint is.
        at: TextLoc,
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The link name given.
        link: String,
        /// The closest existing link name.
        suggestion: Option<String>,
    },
    /// The `base_link` or `tip_link` option names no link.
    #[error("{}: {option} = `{link}` is not a link of this URDF; allowed: {known}", file.display())]
    UnknownOptionLink {
        /// The URDF file.
        file: PathBuf,
        /// `base_link` or `tip_link`.
        option: &'static str,
        /// The name given.
        link: String,
        /// The URDF's link names (the first few).
        known: String,
    },
    /// A link is the child of two joints.
    #[error("{}:{at}: link `{link}` is the child of joint `{joint}` and of joint `{other_joint}`; a URDF is a tree: each link has at most one parent joint", file.display())]
    TwoParents {
        /// The URDF file.
        file: PathBuf,
        /// Where the second joint is.
        at: TextLoc,
        /// The link.
        link: String,
        /// The second joint.
        joint: String,
        /// The first joint.
        other_joint: String,
    },
    /// The joints form a loop.
    #[error("{}: the joints form a cycle through link `{link}`; a URDF is a tree", file.display())]
    Cycle {
        /// The URDF file.
        file: PathBuf,
        /// A link on the cycle.
        link: String,
    },
    /// Not exactly one root link.
    #[error("{}: {} root links ({}); a URDF has exactly one link that is no joint's child", file.display(), roots.len(), roots.join(", "))]
    Roots {
        /// The URDF file.
        file: PathBuf,
        /// The links without a parent joint.
        roots: Vec<String>,
    },
    /// The tip is not in the base's subtree.
    #[error("{}: tip link `{tip}` is not below base link `{base}`; allowed: a tip_link in base_link's subtree", file.display())]
    TipNotBelowBase {
        /// The URDF file.
        file: PathBuf,
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// No tip given, no `tool0`, and not exactly one leaf.
    #[error("{}: no tip_link given, no link `tool0`, and {} leaf links below `{base}` ({}); set tip_link", file.display(), leaves.len(), leaves.join(", "))]
    AmbiguousTip {
        /// The URDF file.
        file: PathBuf,
        /// The base link.
        base: String,
        /// The leaves found.
        leaves: Vec<String>,
    },
    /// A joint type other than revolute, continuous or fixed on the chain.
    #[error("{}:{at}: joint `{joint}` is `{kind}`; joints between base_link and tip_link must be revolute, continuous or fixed", file.display())]
    UnsupportedJoint {
        /// The URDF file.
        file: PathBuf,
        /// Where.
        at: TextLoc,
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A mimic joint on the chain.
    #[error("{}:{at}: joint `{joint}` has <mimic>; mimic joints are not supported between base_link and tip_link (only independent revolute, continuous and fixed joints)", file.display())]
    Mimic {
        /// The URDF file.
        file: PathBuf,
        /// Where.
        at: TextLoc,
        /// The joint.
        joint: String,
    },
    /// Not six moving joints on the chain.
    #[error("{}: the chain from `{base}` to `{tip}` has {} moving joints ({}); exactly 6 revolute joints are supported", file.display(), joints.len(), joints.join(", "))]
    JointCount {
        /// The URDF file.
        file: PathBuf,
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
        /// The moving joints found, base first.
        joints: Vec<String>,
    },
    /// A `package://` URI whose package is in none of the package dirs.
    #[error("{}:{at}: link `{link}`: mesh `{uri}`: no `{}` in any package dir ({}); allowed: package://NAME/rest with DIR/NAME/rest an existing file for a DIR in package_dirs", file.display(), uri.trim_start_matches("package://"), searched.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "))]
    Package {
        /// The URDF file.
        file: PathBuf,
        /// Where the mesh element is.
        at: TextLoc,
        /// The link.
        link: String,
        /// The URI given, `package://NAME/rest`.
        uri: String,
        /// The package dirs searched.
        searched: Vec<PathBuf>,
    },
    /// A collision mesh that cannot be used.
    #[error("{}:{at}: link `{link}`: collision mesh `{}` {problem}", file.display(), mesh.display())]
    Mesh {
        /// The URDF file.
        file: PathBuf,
        /// Where the mesh element is.
        at: TextLoc,
        /// The link.
        link: String,
        /// The mesh file.
        mesh: PathBuf,
        /// What is wrong with it.
        #[source]
        problem: MeshProblem,
    },
    /// The folded joints do not make a valid chain.
    #[error("{}: the joints between base_link and tip_link do not form a valid chain: {source}", file.display())]
    Chain {
        /// The URDF file.
        file: PathBuf,
        /// Why.
        #[source]
        source: crate::kinematics::ChainError,
    },
}
