//! JBI writer/parser: round trip, leniency, and errors with line and column.

use cadpath::jbi::{Inst, Job, Rectan, Target};

fn job() -> Job {
    let down = |x: f64, y: f64, z: f64| Rectan {
        values: [x, y, z, 180.0, 0.0, 0.0],
        pulse: false,
        rconf: [1, 0, 0, 0, 0, 0],
        tool: 1,
    };
    Job {
        name: "PICK-1".into(),
        date: "2026/12/12 06:30".into(),
        comment: Some("CELLCTL TEST".into()),
        positions: vec![
            down(450.0, 0.0, 400.0),
            down(500.0, -200.0, 120.5),
            down(500.0, -200.0, 250.0),
        ],
        kept: Default::default(),
        instructions: vec![
            Inst::Comment("APPROACH".into()),
            Inst::MovJ {
                pos: 0,
                vj_pct: 10.0,
                pl: None,
            },
            Inst::MovL {
                pos: 1,
                v_mm_s: 50.0,
                pl: Some(0),
            },
            Inst::Dout {
                output: 1,
                on: true,
            },
            Inst::Timer { t_s: 0.2 },
            Inst::MovL {
                pos: 2,
                v_mm_s: 100.0,
                pl: Some(3),
            },
            Inst::Other("WAIT IN#(1)=ON T=2.00".into()),
        ],
    }
}

#[test]
fn written_jobs_parse_back_to_the_same_job() {
    for target in [Target::Nx100, Target::Dx100] {
        let text = job().write(target).unwrap();
        assert!(text.ends_with("END\r\n"));
        assert!(text.lines().all(|l| !l.contains('\t')));
        assert_eq!(
            text.matches("\r\n").count(),
            text.lines().count(),
            "CR LF on every line"
        );
        assert!(text.contains("///NPOS 3,0,0,0,0,0"));
        let rconf = text.lines().find(|l| l.starts_with("///RCONF")).unwrap();
        assert_eq!(
            rconf.split(',').count(),
            if target == Target::Nx100 { 8 } else { 24 }
        );
        assert!(text.contains("C00001=500.000,-200.000,120.500,180.0000,0.0000,0.0000"));
        assert!(text.contains("MOVL C00001 V=50.0 PL=0"));
        let back = Job::parse(&text, "PICK-1.JBI").unwrap();
        assert_eq!(back, job());
    }
}

#[test]
fn the_parser_is_lenient_where_controllers_are() {
    let text = "/JOB\n//NAME OLD\n//POS\n///NPOS 1,0,0,0,0,0  \n///TOOL 0\n///POSTYPE BASE\n///RECTAN\n\
                ///RCONF 1,0,0,0,0,0,0,0\nC00000=1.00,-0.000,3.0,180.00,0.0,0.0\n//INST\n///DATE 2020/01/01 00:00\n\
                ///ATTR SC,RW,RJ\n///FRAME BASE\n///GROUP1 RB1\nNOP\nMOVJ C00000 VJ=5.00\nCALL JOB:OTHER\nEND\n";
    let j = Job::parse(text, "OLD.JBI").unwrap();
    assert_eq!(j.positions[0].values[0], 1.0);
    assert_eq!(j.instructions[1], Inst::Other("CALL JOB:OTHER".into()));
}

#[test]
fn errors_name_file_line_and_column() {
    let good = job().write(Target::Dx100).unwrap();
    let npos = good.replace("///NPOS 3,", "///NPOS 4,");
    let e = Job::parse(&npos, "PICK-1.JBI").unwrap_err().to_string();
    assert!(
        e.starts_with("PICK-1.JBI:4:") && e.contains("declares 4"),
        "{e}"
    );
    let no_end = good.replace("END\r\n", "");
    let e = Job::parse(&no_end, "PICK-1.JBI").unwrap_err().to_string();
    assert!(e.contains("missing NOP or END"), "{e}");
    let bad_num = good.replace(
        "C00002=500.000,-200.000,250.000",
        "C00002=500.000,-2x0.000,250.000",
    );
    let e = Job::parse(&bad_num, "PICK-1.JBI").unwrap_err().to_string();
    assert!(e.contains(":16:") && e.contains("`-2x0.000`"), "{e}");
    let missing = good.replace("MOVL C00002", "MOVL C00009");
    let e = Job::parse(&missing, "PICK-1.JBI").unwrap_err().to_string();
    assert!(e.contains("C00009 does not exist"), "{e}");
}

#[test]
fn the_writer_refuses_what_a_controller_would_reject() {
    let mut j = job();
    j.name = "TOO-LONG-NAME".into();
    assert!(j.write(Target::Nx100).is_err());
    assert!(j.write(Target::Dx100).is_ok());
    let mut j = job();
    j.instructions.push(Inst::MovJ {
        pos: 0,
        vj_pct: 10.0,
        pl: None,
    });
    let e = j.write(Target::Dx100).unwrap_err().to_string();
    assert!(e.contains("C00000 is used by 2 moves"), "{e}");
    let mut j = job();
    j.instructions.push(Inst::Timer { t_s: 0.0 });
    assert!(j.write(Target::Dx100).is_err());
}
