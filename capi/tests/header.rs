//! `include/pardyn.h` is the header cbindgen generates from `src/lib.rs`: this fails when the
//! committed header has drifted from the code. `PARDYN_UPDATE_HEADER=1 cargo test -p pardyn-capi
//! --test header` rewrites it.

use std::path::Path;

#[test]
fn the_committed_header_is_the_generated_one() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen parses src/lib.rs");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let generated = String::from_utf8(generated).expect("the header is UTF-8");
    let path = crate_dir.join("include/pardyn.h");
    if std::env::var_os("PARDYN_UPDATE_HEADER").is_some() {
        std::fs::write(&path, &generated).expect("write include/pardyn.h");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/pardyn.h differs from the header of src/lib.rs: regenerate it with \
         PARDYN_UPDATE_HEADER=1 cargo test -p pardyn-capi --test header, and commit it"
    );
}
