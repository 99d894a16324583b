//! Public job files (`tests/data/jobs/`, sources and licences in its README) parse, load on the
//! emulated controller as a controller would load them, and the ways a load must fail fail with
//! the documented codes (docs/jbi.md §9).

use nx100::emulator::job::load_check;
use nx100::emulator::Family;
use nx100::jbi::Job;

fn jobs() -> Vec<(String, String)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/jobs");
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("jbi")))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p.file_name().unwrap().to_string_lossy().into_owned(), text)
        })
        .collect();
    out.sort();
    out
}

/// The job's own name, from its `//NAME` line (the files are stored under their source path).
fn name_of(text: &str) -> String {
    text.lines()
        .find_map(|l| l.strip_prefix("//NAME "))
        .unwrap()
        .trim()
        .to_string()
}

#[test]
fn every_public_job_parses_and_loads() {
    let all = jobs();
    assert!(all.len() >= 17, "{} files", all.len());
    for (file, text) in &all {
        let job = Job::parse(text, file).unwrap_or_else(|e| panic!("{file}: {e}"));
        let family = if file.starts_with("DX100") {
            Family::Dx100
        } else {
            Family::Dx200
        };
        let name = format!("{}.JBI", name_of(text));
        assert_eq!(job.name, name_of(text), "{file}");
        load_check(&name, text.as_bytes(), family).unwrap_or_else(|e| panic!("{file}: {e:?}"));
    }
}

#[test]
fn loads_that_a_controller_refuses_get_the_documented_codes() {
    let (_, init) = jobs()
        .into_iter()
        .find(|(f, _)| f == "DX100__single_arm__INIT_ROS.JBI")
        .unwrap();
    // G2: the name must equal the file name (4190).
    assert_eq!(
        load_check("OTHER.JBI", init.as_bytes(), Family::Dx100)
            .unwrap_err()
            .0,
        0x4190
    );
    // G10: NOP first and END last (5130).
    let no_end = init.trim_end().strip_suffix("END").unwrap().to_string();
    assert_eq!(
        load_check("INIT_ROS.JBI", no_end.as_bytes(), Family::Dx100)
            .unwrap_err()
            .0,
        0x5130
    );
    // G1: ASCII only (5170).
    let accent = init.replace("ROS-START", "ROS-STÄRT");
    assert_eq!(
        load_check("INIT_ROS.JBI", accent.as_bytes(), Family::Dx100)
            .unwrap_err()
            .0,
        0x5170
    );
    // G4: NPOS counts match the position lines (5180).
    let npos = init.replace("///NPOS 0,0,0,0,0,0", "///NPOS 1,0,0,0,0,0");
    assert_eq!(
        load_check("INIT_ROS.JBI", npos.as_bytes(), Family::Dx100)
            .unwrap_err()
            .0,
        0x5180
    );
}

/// A relative job with the 8-field RCONF most NX100/DX100-era files carry (docs/jbi.md §4.2).
const EIGHT_FIELD: &str = "/JOB\r\n//NAME EIGHT\r\n//POS\r\n///NPOS 2,0,0,0,0,0\r\n///TOOL 1\r\n\
///POSTYPE BASE\r\n///RECTAN\r\n///RCONF 0,0,0,0,0,0,0,0\r\n\
C00000=450.000,-200.000,350.000,180.0000,0.0000,0.0000\r\n\
C00001=450.000,0.000,300.000,180.0000,0.0000,0.0000\r\n//INST\r\n///DATE 2026/01/01 00:00\r\n\
///ATTR SC,RW,RJ\r\n////FRAME BASE\r\n///GROUP1 RB1\r\nNOP\r\nMOVJ C00000 VJ=10.00\r\n\
MOVL C00001 V=100.0\r\nEND\r\n";

#[test]
fn rconf_with_5_to_24_fields_loads_and_other_counts_are_refused() {
    for family in [Family::Dx100, Family::Dx200] {
        load_check("EIGHT.JBI", EIGHT_FIELD.as_bytes(), family).unwrap();
        for n in [5usize, 6, 24] {
            let fields = vec!["0"; n].join(",");
            let text = EIGHT_FIELD.replace("0,0,0,0,0,0,0,0\r\n", &format!("{fields}\r\n"));
            load_check("EIGHT.JBI", text.as_bytes(), family)
                .unwrap_or_else(|e| panic!("{n} fields: {e:?}"));
        }
        for n in [4usize, 25] {
            let fields = vec!["0"; n].join(",");
            let text = EIGHT_FIELD.replace("0,0,0,0,0,0,0,0\r\n", &format!("{fields}\r\n"));
            let (code, why) = load_check("EIGHT.JBI", text.as_bytes(), family).unwrap_err();
            assert_eq!(code, 0x5120, "{n} fields: {why}");
        }
    }
}
