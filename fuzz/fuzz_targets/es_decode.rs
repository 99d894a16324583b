//! The NX100 Ethernet Server decoders on arbitrary bytes: lines, headers, start requests,
//! banners, answers and every command's data must never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nx100::es::{parse_banner, parse_header, parse_start, take_answer, take_line, Command};

fuzz_target!(|b: &[u8]| {
    for at_end in [false, true] {
        let _ = take_line(b, at_end);
        let _ = take_answer(b, at_end);
    }
    let s = String::from_utf8_lossy(b);
    let _ = parse_start(&s);
    let _ = parse_banner(&s);
    let _ = parse_header(&s);
    for name in [
        "RPOSC", "SAVEV", "IOREAD", "JWAIT", "MODE", "CYCLE", "MDSP", "START", "JSEQ", "LOADV",
        "MOVJ", "MOVL", "IMOV", "PMOVJ", "IOWRITE", "HOLD",
    ] {
        let _ = Command::parse(name, &s);
    }
});
