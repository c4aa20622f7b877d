//! `uniffi-bindgen`: writes the Kotlin and Swift bindings from the built library
//! (`make bindings`; `uniffi-bindgen generate --library target/release/libhooke_ffi.so ...`).

fn main() {
    uniffi::uniffi_bindgen_main()
}
