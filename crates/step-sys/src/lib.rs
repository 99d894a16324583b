//! STEP assemblies through OpenCASCADE's STEP/XCAF reader (AP203, AP214, AP242): the C++ shim in
//! `shim/` walks the file's product tree into a flat list of nodes, and [`read`] copies it into
//! Rust values. The shim catches every OCCT exception; this crate's `unsafe` is the FFI calls and
//! nothing else.
//!
//! Lengths are OCCT's (the reader converts every representation's unit, so a file mixing inch and
//! millimetre contexts comes out in one unit): [`StepAssembly::unit_m`] metres each.

use std::ffi::{c_char, c_int, CStr, CString};
use std::path::Path;

#[repr(C)]
struct CsAssembly {
    _private: [u8; 0],
}

#[repr(C)]
struct CsNode {
    name: *const c_char,
    product: *const c_char,
    path: *const c_char,
    parent: i64,
    group: i32,
    has_geometry: i32,
    placement: [f64; 12],
    lo: [f64; 3],
    hi: [f64; 3],
    vertices: *const f64,
    vertex_count: usize,
    triangles: *const u32,
    triangle_count: usize,
}

extern "C" {
    fn cs_read(path: *const c_char, err: *mut c_char, err_len: usize) -> *mut CsAssembly;
    fn cs_unit_m(a: *const CsAssembly) -> f64;
    fn cs_node_count(a: *const CsAssembly) -> usize;
    fn cs_node(a: *const CsAssembly, i: usize, out: *mut CsNode) -> c_int;
    fn cs_free(a: *mut CsAssembly);
}

/// One node of a STEP assembly: a sub-assembly or a placed part.
#[derive(Debug, Clone, PartialEq)]
pub struct StepNode {
    /// The instance's name (a top-level shape's is its product's).
    pub name: String,
    /// The product (part or sub-assembly definition) it is an instance of.
    pub product: String,
    /// Instance names from the top down, `/`-separated.
    pub path: String,
    /// Index of the parent node in [`StepAssembly::nodes`].
    pub parent: Option<usize>,
    /// A sub-assembly: its placement composes into its components; it has no geometry.
    pub group: bool,
    /// World placement, rows of (rotation | translation), translation in the assembly's unit.
    pub placement: [[f64; 4]; 3],
    /// Exact bounds of the placed geometry (world frame, the unit), if it has any.
    pub bounds: Option<([f64; 3], [f64; 3])>,
    /// The placed geometry's tessellation (world frame, the unit).
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// A STEP file read: every node, depth first from the top-level shapes.
#[derive(Debug, Clone, PartialEq)]
pub struct StepAssembly {
    /// Metres per length unit of the nodes.
    pub unit_m: f64,
    /// The nodes; a node's parent comes before it.
    pub nodes: Vec<StepNode>,
}

/// OCCT's application object and message printers are process-wide: one read at a time.
static READING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Reads `path`; the error says what was wrong with the file (the caller names the file).
pub fn read(path: &Path) -> Result<StepAssembly, String> {
    let c_path = CString::new(path.as_os_str().as_encoded_bytes())
        .map_err(|_| "the path has a NUL byte".to_string())?;
    let mut err = vec![0 as c_char; 1024];
    let _one = READING
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    // SAFETY: c_path is NUL-terminated and err is err.len() bytes; the shim catches every
    // exception and writes at most err_len bytes, NUL-terminated.
    let a = unsafe { cs_read(c_path.as_ptr(), err.as_mut_ptr(), err.len()) };
    if a.is_null() {
        // SAFETY: the shim NUL-terminates err on failure (it starts zeroed).
        let m = unsafe { CStr::from_ptr(err.as_ptr()) }
            .to_string_lossy()
            .into_owned();
        return Err(if m.is_empty() {
            "the STEP reader failed without a message".to_string()
        } else {
            m
        });
    }
    let out = copy(a);
    // SAFETY: a came from cs_read and is freed once.
    unsafe { cs_free(a) };
    Ok(out)
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: the shim's strings are NUL-terminated and live as long as the assembly.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

fn copy(a: *const CsAssembly) -> StepAssembly {
    // SAFETY: a is a live assembly from cs_read.
    let (unit_m, count) = unsafe { (cs_unit_m(a), cs_node_count(a)) };
    let mut nodes = Vec::with_capacity(count);
    for i in 0..count {
        let mut n = std::mem::MaybeUninit::<CsNode>::uninit();
        // SAFETY: i < count; cs_node fills every field of `n` when it returns 0.
        if unsafe { cs_node(a, i, n.as_mut_ptr()) } != 0 {
            continue;
        }
        // SAFETY: filled above.
        let n = unsafe { n.assume_init() };
        let vertices = if n.vertices.is_null() || n.vertex_count == 0 {
            Vec::new()
        } else {
            // SAFETY: the shim's vertex array holds vertex_count xyz triples.
            unsafe { std::slice::from_raw_parts(n.vertices, 3 * n.vertex_count) }
                .chunks_exact(3)
                .map(|v| [v[0], v[1], v[2]])
                .collect()
        };
        let triangles = if n.triangles.is_null() || n.triangle_count == 0 {
            Vec::new()
        } else {
            // SAFETY: the shim's triangle array holds triangle_count index triples.
            unsafe { std::slice::from_raw_parts(n.triangles, 3 * n.triangle_count) }
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect()
        };
        let m = n.placement;
        nodes.push(StepNode {
            name: text(n.name),
            product: text(n.product),
            path: text(n.path),
            parent: usize::try_from(n.parent).ok(),
            group: n.group != 0,
            placement: [
                [m[0], m[1], m[2], m[3]],
                [m[4], m[5], m[6], m[7]],
                [m[8], m[9], m[10], m[11]],
            ],
            bounds: (n.has_geometry != 0).then_some((n.lo, n.hi)),
            vertices,
            triangles,
        });
    }
    StepAssembly { unit_m, nodes }
}
