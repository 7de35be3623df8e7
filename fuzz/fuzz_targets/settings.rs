//! The experiment settings reader on arbitrary bytes, layered over the defaults as `--config` is:
//! it may reject them, never panic; what it accepts validates and writes back to the same settings.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurogen::spec::Settings;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(layer) = Settings::parse_layer(text, "fuzz.toml") else { return };
    let Ok(settings) = Settings::from_layers(&[("fuzz.toml".into(), layer)]) else { return };
    settings.validate("fuzz.toml").expect("accepted settings validate");
    let written = settings.to_toml();
    let layer = Settings::parse_layer(&written, "written.toml").expect("written settings parse");
    let again = Settings::from_layers(&[("written.toml".into(), layer)]).expect("written settings load");
    assert_eq!(again.to_toml(), written);
});
