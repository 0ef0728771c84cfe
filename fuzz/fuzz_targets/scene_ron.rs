//! Fuzz target: RON scene parsing, validation, and the first frame's IFS.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    nimbus_fuzz_common(data, "fuzz.ron");
});

fn nimbus_fuzz_common(data: &[u8], name: &str) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(scene) = nimbus::scene::parse_scene(text, std::path::Path::new(name)) {
        if scene.frame_count() <= 1000 {
            let _ = scene.frame_ifs(0);
            let _ = scene.frame_ifs(scene.frame_count() - 1);
        }
    }
}
