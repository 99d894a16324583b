use super::*;

/// §8 of the reference, byte for byte: what a client sends and what the server answers.
#[test]
fn the_reference_exchange_encodes_and_parses_byte_for_byte() {
    assert_eq!(
        start_request(Some(-1)),
        "CONNECT Robot_access Keep-Alive:-1\r\n"
    );
    let b = banner("NX", "Ver1.00", Some(-1));
    assert_eq!(b, "OK: NX Information Server(Ver1.00) Keep-Alive:-1.\r\n");
    assert_eq!(
        parse_banner(b.trim_end()).unwrap(),
        Banner {
            product: Some("NX".into()),
            keep_alive: Some(-1)
        }
    );
    assert_eq!(Command::Rstats.encode(), "HOSTCTRL_REQUEST RSTATS 0\r\n");
    assert_eq!(Answer::Ok("RSTATS".into()).encode(), "OK: RSTATS\r\n");
    assert_eq!(Answer::Data("194,64".into()).encode(), "194,64\r");
    let rposc = Command::Rposc {
        coord: 0,
        ext: false,
    };
    assert_eq!(rposc.encode(), "HOSTCTRL_REQUEST RPOSC 4\r\n0,0\r");
    assert_eq!(
        Command::Svon(true).encode(),
        "HOSTCTRL_REQUEST SVON 2\r\n1\r"
    );
    assert_eq!(Answer::Done.encode(), "0000\r\n");
    assert_eq!(
        Command::Start(Some("NOSUCHJ".into())).encode(),
        "HOSTCTRL_REQUEST START 8\r\nNOSUCHJ\r"
    );
    assert_eq!(
        Answer::not_successful("START", 4040).encode(),
        "ERROR: START is not successful(4040).\r\n"
    );
    // The server's side of the same bytes, as one stream read in pieces.
    let stream = b"OK: RPOSC\r\n353.769,202.779,120.658,-1.3400,35.7800,27.8400,0,0\r0000\r\nERROR: START is not successful(4040).\r\n";
    let mut at = 0;
    let mut got = Vec::new();
    while let Some((a, n)) = take_answer(&stream[at..], true).unwrap() {
        got.push(a);
        at += n;
    }
    assert_eq!(at, stream.len());
    assert_eq!(got[0], Answer::Ok("RPOSC".into()));
    assert_eq!(
        got[1].numbers().unwrap(),
        [353.769, 202.779, 120.658, -1.34, 35.78, 27.84, 0.0, 0.0]
    );
    assert_eq!(got[2], Answer::Done);
    assert_eq!(
        got[3],
        Answer::Error {
            text: "START is not successful".into(),
            code: Some(4040)
        }
    );
    assert_eq!(interpreter_meaning(4040), "specified job does not exist");
}

#[test]
fn start_requests_and_banners_are_read_leniently() {
    for (line, ka) in [
        ("CONNECT Robot_access", None),
        ("connect robot_access keep-alive:5", Some(5)),
        ("CONNECT Robot_access KeepAlive:-1", Some(-1)),
    ] {
        assert_eq!(parse_start(line).unwrap().keep_alive, ka, "{line}");
    }
    for bad in [
        "GET / HTTP/1.1",
        "CONNECT Robot_access Keep-Alive:1",
        "CONNECT",
    ] {
        assert!(parse_start(bad).is_err(), "{bad}");
    }
    let yr = parse_banner("OK:YR Information Server(Ver) Keep-Alive:-1.").unwrap();
    assert_eq!(
        (yr.product.as_deref(), yr.keep_alive),
        (Some("YR"), Some(-1))
    );
    assert!(parse_banner("NG: HTTP Error Response").is_err());
}

#[test]
fn lines_end_at_lf_crlf_or_a_bare_cr() {
    assert_eq!(take_line(b"A\r\nB", false).unwrap(), Some(("A", 3)));
    assert_eq!(take_line(b"A\nB", false).unwrap(), Some(("A", 2)));
    assert_eq!(take_line(b"A\rB", false).unwrap(), Some(("A", 2)));
    // A final CR may still be followed by its LF.
    assert_eq!(take_line(b"A\r", false).unwrap(), None);
    assert_eq!(take_line(b"A\r", true).unwrap(), Some(("A", 2)));
    assert!(take_line(&[b'x'; 2000], false).is_err());
}

#[test]
fn commands_round_trip_through_the_wire() {
    let target = MoveTarget {
        coord: 0,
        xyz_mm: [353.769, 202.779, 120.658],
        rxyz_deg: [-1.34, 35.78, 27.84],
        figure: 1,
        tool: 2,
        ext: [0; 6],
    };
    let all = [
        Command::Ralarm,
        Command::Rposj,
        Command::Rposc {
            coord: 1,
            ext: true,
        },
        Command::Rstats,
        Command::Rjseq,
        Command::Rgroup,
        Command::Rjdir("*".into()),
        Command::Savev {
            var: VarType::D,
            index: 5,
        },
        Command::Ioread {
            start: 10010,
            count: 16,
        },
        Command::Jwait(-1.0),
        Command::Hold(true),
        Command::Reset,
        Command::Cancel,
        Command::Mode { play: true },
        Command::Cycle(CycleMode::OneCycle),
        Command::Hlock(false),
        Command::Svon(false),
        Command::Mdsp("HELLO, CELL".into()),
        Command::Start(None),
        Command::Start(Some("PICKPLC".into())),
        Command::Delete("OLD".into()),
        Command::Setmj("PICKPLC".into()),
        Command::Jseq {
            job: "PICKPLC".into(),
            line: 7,
        },
        Command::Loadv {
            var: VarType::I,
            index: 3,
            value: vec!["-12".into()],
        },
        Command::Movj {
            speed_pct: 10.0,
            target,
        },
        Command::Movl {
            orientation: false,
            speed: 100.0,
            target,
        },
        Command::Imov {
            orientation: false,
            speed: 20.0,
            target,
        },
        Command::Pmovj {
            speed_pct: 5.0,
            pulses: [1, -2, 3, -4, 5, -6],
            tool: 0,
            ext: [0; 6],
        },
        Command::Iowrite {
            start: 27010,
            count: 8,
            bytes: vec![5],
        },
    ];
    for c in all {
        let wire = c.encode();
        let (header_line, used) = take_line(wire.as_bytes(), true).unwrap().unwrap();
        let h = parse_header(header_line).unwrap();
        let rest = &wire.as_bytes()[used..];
        assert_eq!(h.size, rest.len(), "{wire:?}: size counts the CR");
        let data = if h.size == 0 {
            ""
        } else {
            take_line(rest, true).unwrap().unwrap().0
        };
        assert_eq!(Command::parse(&h.name, data).unwrap(), c, "{wire:?}");
    }
}

#[test]
fn bad_data_gets_the_interpreter_codes() {
    let code = |name: &str, data: &str| Command::parse(name, data).unwrap_err().interpreter_code();
    assert_eq!(code("SVON", "1,2"), Some(1011));
    assert_eq!(code("SVON", "2"), Some(1012));
    assert_eq!(code("MOVJ", "0,0,1,2,3,4,5,6,0,0"), Some(1012)); // speed 0 %
    assert_eq!(code("MOVJ", "10,0,1,2"), Some(1011));
    let long = "X".repeat(31);
    assert_eq!(code("MDSP", &long), Some(1013));
    assert_eq!(code("IOWRITE", "27010,16,1"), Some(1011)); // 16 signals need 2 bytes
    assert!(matches!(
        Command::parse("WRITE", ""),
        Err(EsError::UnknownCommand { .. })
    ));
}

proptest::proptest! {
    #[test]
    fn decoders_never_panic_on_any_bytes(b in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..1500), at_end in proptest::prelude::any::<bool>()) {
        let _ = take_line(&b, at_end);
        let _ = take_answer(&b, at_end);
        let s = String::from_utf8_lossy(&b);
        let _ = parse_start(&s);
        let _ = parse_banner(&s);
        let _ = parse_header(&s);
        if let Some((name, data)) = s.split_once(' ') {
            let _ = Command::parse(name, data);
        }
        for name in ["MOVJ", "MOVL", "IMOV", "PMOVJ", "IOWRITE", "LOADV", "SAVEV", "JSEQ", "RPOSC", "MDSP"] {
            let _ = Command::parse(name, &s);
        }
    }
}

fn fixed(v: f64, d: usize) -> String {
    let mut s = String::new();
    super::command::push_fixed(&mut s, v, d);
    s
}

#[test]
fn fixed_point_fields_are_what_format_writes_at_ties_and_edges() {
    for v in [
        0.0,
        -0.0,
        0.0005,
        -0.0005,
        0.00049999,
        1.0005,
        2.5,
        -2.5,
        0.125,
        1e11,
        -1e13,
        123.45675,
        f64::NAN,
        f64::INFINITY,
        5e-324,
    ] {
        for d in 0..=4 {
            assert_eq!(fixed(v, d), format!("{v:.d$}"), "{v} to {d} decimals");
        }
    }
    // Every exact tie of the fourth decimal in ±2 (k/20000), and its neighbours.
    for k in -40_000i64..40_000 {
        let v = k as f64 / 20_000.0;
        for w in [v, v.next_up(), v.next_down()] {
            assert_eq!(fixed(w, 4), format!("{w:.4}"), "{w:e}");
            assert_eq!(fixed(w, 3), format!("{w:.3}"), "{w:e}");
        }
    }
}

proptest::proptest! {
    #[test]
    fn fixed_point_fields_match_format(v in -1.0e7f64..1.0e7, d in 0usize..=4) {
        proptest::prop_assert_eq!(fixed(v, d), format!("{v:.d$}"));
    }

    /// A motion command's wire text against the §6.5 layout written out with `format!` here.
    #[test]
    fn a_movl_is_encoded_as_its_fields_written_out(
        xyz in proptest::array::uniform3(-3000.0f64..3000.0),
        rxyz in proptest::array::uniform3(-180.0f64..180.0),
        speed in 0.1f64..1500.0,
        tool in 0u8..16,
        figure in 0u8..8,
        ext in proptest::array::uniform6(proptest::prelude::any::<i32>()),
    ) {
        let c = Command::Movl {
            orientation: false,
            speed,
            target: MoveTarget { coord: 0, xyz_mm: xyz, rxyz_deg: rxyz, figure, tool, ext },
        };
        let data = format!(
            "0,{speed:.1},0,{:.3},{:.3},{:.3},{:.4},{:.4},{:.4},{figure},{tool},{},{},{},{},{},{}",
            xyz[0], xyz[1], xyz[2], rxyz[0], rxyz[1], rxyz[2],
            ext[0], ext[1], ext[2], ext[3], ext[4], ext[5]
        );
        proptest::prop_assert_eq!(
            c.encode(),
            format!("HOSTCTRL_REQUEST MOVL {}\r\n{data}\r", data.len() + 1)
        );
        proptest::prop_assert_eq!(c.fields().join(","), data);
    }

    /// PMOVJ's integer fields, negative and extreme ones included.
    #[test]
    fn a_pmovj_is_encoded_as_its_fields_written_out(
        pulses in proptest::array::uniform6(proptest::prelude::any::<i32>()),
        speed_pct in 0.01f64..100.0,
        tool in 0u8..64,
    ) {
        let c = Command::Pmovj { speed_pct, pulses, tool, ext: [i32::MIN, -1, 0, 1, i32::MAX, 7] };
        let p = pulses.map(|v| v.to_string()).join(",");
        let data = format!("{speed_pct:.2},{p},{tool},{},-1,0,1,{},7", i32::MIN, i32::MAX);
        proptest::prop_assert_eq!(
            c.encode(),
            format!("HOSTCTRL_REQUEST PMOVJ {}\r\n{data}\r", data.len() + 1)
        );
    }
}

/// Numbers as `str::parse` reads them, bit for bit (the fast path's exactness rests on it).
fn same_as_std(s: &str) {
    let std = s.parse::<f64>().ok().filter(|v| v.is_finite());
    let fast = super::command::parse_real(s);
    assert_eq!(fast.map(f64::to_bits), std.map(f64::to_bits), "`{s}`");
}

#[test]
fn reals_parse_as_std_parses_them_at_the_edges() {
    for s in [
        "0",
        "-0",
        "-0.000",
        "+1",
        "1.",
        ".5",
        "-.5",
        ".",
        "-",
        "+",
        "",
        "1..2",
        "1.2.3",
        "1e3",
        "1E-3",
        "inf",
        "-inf",
        "NaN",
        "0x10",
        " 1",
        "1 ",
        "--1",
        "999999999999999",
        "9999999999999999",
        "0.000000000000001",
        "123456789012.345",
        "1234567890123456.7",
        "0.1",
        "0.2",
        "0.3",
        "353.769",
        "-1.3400",
        "1e400",
        "00000000000000001",
    ] {
        same_as_std(s);
    }
}

proptest::proptest! {
    #[test]
    fn reals_parse_as_std_parses_them(v in proptest::prelude::any::<f64>(), d in 0usize..=16) {
        same_as_std(&format!("{v:.d$}"));
        same_as_std(&format!("{v}"));
    }

    #[test]
    fn decimal_strings_parse_as_std_parses_them(s in "[-+]?[0-9]{0,17}(\\.[0-9]{0,17})?") {
        same_as_std(&s);
    }
}
