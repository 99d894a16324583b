//! Builds the C++ shim against the system's OpenCASCADE (Debian: `libocct-data-exchange-dev`)
//! and links the OCCT toolkits it uses. `OCCT_INCLUDE_DIR` and `OCCT_LIB_DIR` point elsewhere.

use std::path::PathBuf;

/// The OCCT toolkits the STEP/XCAF reader, the bounds and the mesher need.
const TOOLKITS: &[&str] = &[
    "TKXDESTEP",
    "TKSTEP",
    "TKSTEPAttr",
    "TKSTEP209",
    "TKSTEPBase",
    "TKXSBase",
    "TKXCAF",
    "TKVCAF",
    "TKCAF",
    "TKLCAF",
    "TKCDF",
    "TKMesh",
    "TKBO",
    "TKShHealing",
    "TKTopAlgo",
    "TKGeomAlgo",
    "TKBRep",
    "TKGeomBase",
    "TKG3d",
    "TKG2d",
    "TKMath",
    "TKernel",
];

fn main() {
    println!("cargo:rerun-if-changed=shim/step_shim.cpp");
    println!("cargo:rerun-if-changed=shim/step_shim.h");
    println!("cargo:rerun-if-env-changed=OCCT_INCLUDE_DIR");
    println!("cargo:rerun-if-env-changed=OCCT_LIB_DIR");
    let include = std::env::var_os("OCCT_INCLUDE_DIR")
        .map_or_else(|| PathBuf::from("/usr/include/opencascade"), PathBuf::from);
    if !include.join("STEPCAFControl_Reader.hxx").is_file() {
        panic!(
            "cellctl-step-sys (the `step` feature) needs OpenCASCADE's headers: \
             {} has no STEPCAFControl_Reader.hxx. On Debian or Ubuntu: \
             `apt-get install libocct-data-exchange-dev`; elsewhere set OCCT_INCLUDE_DIR \
             and OCCT_LIB_DIR",
            include.display()
        );
    }
    cc::Build::new()
        .cpp(true)
        .std("c++17")
        .file("shim/step_shim.cpp")
        .include(&include)
        .include("shim")
        .flag_if_supported("-Wno-deprecated-declarations")
        .flag_if_supported("-Wno-unused-parameter")
        .compile("cellctl_step_shim");
    if let Some(dir) = std::env::var_os("OCCT_LIB_DIR") {
        println!(
            "cargo:rustc-link-search=native={}",
            PathBuf::from(dir).display()
        );
    }
    for tk in TOOLKITS {
        println!("cargo:rustc-link-lib=dylib={tk}");
    }
}
