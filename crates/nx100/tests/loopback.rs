//! The client against the emulated controller over loopback: every high-level operation, the
//! error paths with their documented codes, injected loss and duplication, concurrent clients.

use std::time::Duration;

use cadpath::arm::ArmRobot;
use nx100::emulator::server::{Emulator, Faults, ServerConfig};
use nx100::emulator::{Controller, EmulatorConfig, PointRobot};
use nx100::hses::client::{Client, ClientConfig, ClientError};
use nx100::hses::command::{AxisRecord, Cycle, MoveCartesian, MovePulse, Position, Value, Var};
use nx100::hses::units::{Micrometres, Speed, TenThousandthDeg};

const HOME: [f64; 6] = [400.0, 0.0, 300.0, 180.0, 0.0, 0.0];

fn emulator(cfg: EmulatorConfig, faults: Faults, time_scale: f64) -> Emulator {
    let ctl = Controller::new(cfg, Box::new(PointRobot::new(HOME)));
    let mut sc = ServerConfig::loopback(0, 0);
    sc.faults = faults;
    sc.time_scale = time_scale;
    Emulator::spawn(ctl, sc).expect("bind loopback")
}

/// An emulator that answers nothing (every reply dropped).
fn silent_emulator() -> Emulator {
    emulator(
        EmulatorConfig::default(),
        Faults {
            drop_pct: 100.0,
            ..Faults::default()
        },
        1.0,
    )
}

fn client(e: &Emulator) -> Client {
    Client::with_addrs(e.robot_addr, e.file_addr, fast()).unwrap()
}

fn fast() -> ClientConfig {
    ClientConfig {
        timeout: Duration::from_millis(150),
        file_timeout: Duration::from_millis(300),
        retries: 4,
        ..ClientConfig::default()
    }
}

fn linear_to(xyz_mm: [f64; 3], rxyz_deg: [f64; 3], v_mm_s: f64, kind: u16) -> MoveCartesian {
    MoveCartesian {
        kind,
        robot_group: 1,
        speed: Speed::linear_mm_s(v_mm_s),
        frame: 16,
        xyz: xyz_mm.map(|v| Micrometres::from_mm(v).unwrap()),
        rxyz: rxyz_deg.map(|v| TenThousandthDeg::from_deg(v).unwrap()),
        figure: 0,
        extended_figure: 0,
        tool: 0,
        user_frame: 0,
    }
}

fn code(e: ClientError) -> u16 {
    e.added_status()
        .unwrap_or_else(|| panic!("expected a refusal, got {e}"))
}

#[test]
fn starts_as_a_controller_left_in_remote_playback() {
    let e = emulator(EmulatorConfig::default(), Faults::default(), 1.0);
    let mut c = client(&e);
    let s = c.status().unwrap();
    assert!(s.play() && !s.teach() && s.remote());
    assert!(!s.servo_on() && !s.hold_command() && !s.alarm() && !s.running());
    assert!(s.one_cycle());
    // no undefined bits (§4.3)
    assert_eq!(s.data1 & !0xFF, 0);
    assert_eq!(s.data2 & !0x7E, 0);
    assert!(c.alarms().unwrap().is_empty());
    let names = c.axis_names(1).unwrap();
    assert_eq!(names[0].as_deref(), Some("S"));
    assert_eq!(names[6], None);
    assert_eq!(c.axis_names(101).unwrap()[3].as_deref(), Some("Rx"));
    assert!(c
        .system_info(11)
        .unwrap()
        .version
        .starts_with("CELLCTL-EMU"));
    assert_eq!(c.management_time(1).unwrap().elapsed.len(), 12);
    let p = c.position(true).unwrap();
    assert_eq!(p.data_type, 16);
    assert_eq!(p.mm_deg().0, [400.0, 0.0, 300.0]);
}

#[test]
fn every_variable_kind_round_trips_single_and_plural() {
    let e = emulator(EmulatorConfig::default(), Faults::default(), 1.0);
    let mut c = client(&e);
    let pos = Position {
        data_type: 16,
        figure: 4,
        tool: 1,
        user_frame: 0,
        extended_figure: 0,
        axes: [1, -2, 3, -4, 5, -6, 0, 0],
    };
    let rec = AxisRecord {
        data_type: 0,
        axes: [9, 8, 7, 6, 5, 4, 3, 2],
    };
    let values = [
        (5, Value::B(200)),
        (6, Value::I(-1234)),
        (7, Value::D(-1_000_000)),
        (8, Value::R(1.5)),
        (9, Value::S(b"HELLO".to_vec())),
        (10, Value::S32(b"A THIRTY-TWO BYTE STRING FIELD".to_vec())),
        (11, Value::P(pos)),
        (12, Value::Bp(rec)),
        (13, Value::Ex(rec)),
        (2701, Value::Io(0b1010_0101)),
        (14, Value::M(65_000)),
    ];
    for (i, v) in &values {
        c.write_var(*i, v.clone()).unwrap();
        assert_eq!(&c.read_var(v.var(), *i).unwrap(), v);
    }
    // plural: D 20..30, B 40..44 (even count), P 0..2
    let ds: Vec<Value> = (0..10).map(|k| Value::D(k * 7 - 30)).collect();
    c.write_vars(20, ds.clone()).unwrap();
    assert_eq!(c.read_vars(Var::D, 20, 10).unwrap(), ds);
    let bs: Vec<Value> = (0..4).map(|k| Value::B(k as u8 * 3)).collect();
    c.write_vars(40, bs.clone()).unwrap();
    assert_eq!(c.read_vars(Var::B, 40, 4).unwrap(), bs);
    let ps = vec![Value::P(pos), Value::P(Position::default())];
    c.write_vars(0, ps.clone()).unwrap();
    assert_eq!(c.read_vars(Var::P, 0, 2).unwrap(), ps);
    // single I/O byte helpers
    c.write_io(2702, 0x0F).unwrap();
    assert_eq!(c.read_io(2702).unwrap(), 0x0F);
}

#[test]
fn variable_and_io_errors_carry_the_documented_codes() {
    let e = emulator(EmulatorConfig::default(), Faults::default(), 1.0);
    let mut c = client(&e);
    // D100 does not exist (100 variables): A001
    assert_eq!(code(c.read_var(Var::D, 100).unwrap_err()), 0xA001);
    // general output is read-only over HSES: B002
    assert_eq!(code(c.write_io(1001, 1).unwrap_err()), 0xB002);
    // an I/O byte number that exists nowhere: A001
    assert_eq!(code(c.read_io(9999).unwrap_err()), 0xA001);
    // an odd plural B count is refused before it is sent
    assert!(matches!(
        c.read_vars(Var::B, 0, 3),
        Err(ClientError::Codec(_))
    ));
}

#[test]
fn control_commands_change_the_status_words() {
    let e = emulator(EmulatorConfig::default(), Faults::default(), 1.0);
    let mut c = client(&e);
    c.servo(true).unwrap();
    assert!(c.status().unwrap().servo_on());
    c.hold(true).unwrap();
    assert!(c.status().unwrap().hold_command());
    c.hold(false).unwrap();
    c.cycle(Cycle::Continuous).unwrap();
    let s = c.status().unwrap();
    assert!(s.continuous() && !s.one_cycle() && !s.step());
    c.message("HELLO FROM CELLCTL").unwrap();
    assert_eq!(e.controller().message(), b"HELLO FROM CELLCTL");
    c.servo(false).unwrap();
    assert!(!c.status().unwrap().servo_on());
}

#[test]
fn moves_are_refused_with_the_precondition_codes() {
    let e = emulator(EmulatorConfig::default(), Faults::default(), 1.0);
    let mut c = client(&e);
    let m = linear_to([450.0, 0.0, 300.0], [180.0, 0.0, 0.0], 100.0, 2);
    // servo off → 2070 (the reference's example 8.4)
    assert_eq!(code(c.move_cartesian(m).unwrap_err()), 0x2070);
    assert!(matches!(c.check_ready(), Err(ClientError::NotReady(_))));
    c.servo(true).unwrap();
    c.hold(true).unwrap();
    assert_eq!(code(c.move_cartesian(m).unwrap_err()), 0x2050);
    c.hold(false).unwrap();
    // robot and station group: only robot 1 exists
    let mut bad = m;
    bad.robot_group = 2;
    assert_eq!(code(c.move_cartesian(bad).unwrap_err()), 0xB008);
    let mut slow = m;
    slow.speed = Speed::LinearTenthMmS(0);
    assert_eq!(code(c.move_cartesian(slow).unwrap_err()), 0xB00A);
    // start without a selected job → 4060; unknown job → 4040
    assert_eq!(code(c.start_job().unwrap_err()), 0x4060);
    assert_eq!(code(c.select_job("NOSUCH").unwrap_err()), 0x4040);
    assert_eq!(code(c.select_job("BAD NAME").unwrap_err()), 0x4190);

    let teach = emulator(
        EmulatorConfig {
            teach: true,
            servo: true,
            ..EmulatorConfig::default()
        },
        Faults::default(),
        1.0,
    );
    let mut t = client(&teach);
    assert_eq!(code(t.move_cartesian(m).unwrap_err()), 0x2080);

    let remote_off = emulator(
        EmulatorConfig {
            remote: false,
            ..EmulatorConfig::default()
        },
        Faults::default(),
        1.0,
    );
    let mut r = client(&remote_off);
    assert_eq!(code(r.servo(true).unwrap_err()), 0x2100);
    assert_eq!(code(r.files("").unwrap_err()), 0xE2B2);
}

#[test]
fn an_alarm_blocks_servo_on_until_reset() {
    let e = emulator(
        EmulatorConfig {
            alarm: Some(4107),
            ..EmulatorConfig::default()
        },
        Faults::default(),
        1.0,
    );
    let mut c = client(&e);
    assert!(c.status().unwrap().alarm());
    let alarms = c.alarms().unwrap();
    assert_eq!(alarms.len(), 1);
    assert_eq!(alarms[0].code, 4107);
    assert_eq!(c.alarm_history(1).unwrap().unwrap().code, 4107);
    assert_eq!(c.alarm_detailed(1).unwrap().alarm.code, 4107);
    assert_eq!(code(c.servo(true).unwrap_err()), 0x2060);
    c.reset_alarm().unwrap();
    assert!(!c.status().unwrap().alarm());
    c.servo(true).unwrap();
}

#[test]
fn a_cartesian_move_runs_at_the_commanded_speed_and_ends_at_the_target() {
    let e = emulator(
        EmulatorConfig {
            servo: true,
            ..EmulatorConfig::default()
        },
        Faults::default(),
        1.0,
    );
    let mut c = client(&e);
    c.check_ready().unwrap();
    // 30 mm at 30 mm/s = 1 s of motion (long enough that a scheduling stall of the host cannot
    // hide it)
    c.move_cartesian(linear_to([430.0, 0.0, 300.0], [180.0, 0.0, 0.0], 30.0, 2))
        .unwrap();
    assert!(c.status().unwrap().running(), "running while moving");
    let mid = c.position(true).unwrap().mm_deg().0[0];
    assert!((400.0..430.0).contains(&mid), "x = {mid} mid-move");
    assert!(c
        .wait_idle(Duration::from_secs(3), Duration::from_millis(5))
        .unwrap());
    let (xyz, rxyz) = c.position(true).unwrap().mm_deg();
    assert_eq!(xyz, [430.0, 0.0, 300.0]);
    assert_eq!(rxyz[0].abs(), 180.0);
    // incremental: −10 mm in Z
    c.move_cartesian(linear_to([0.0, 0.0, -10.0], [0.0; 3], 200.0, 3))
        .unwrap();
    c.wait_idle(Duration::from_secs(3), Duration::from_millis(5))
        .unwrap();
    assert_eq!(c.position(true).unwrap().mm_deg().0, [430.0, 0.0, 290.0]);
    // pulse move of the point robot: pulses are µm / 0.0001°
    c.move_pulse(MovePulse {
        kind: 1,
        robot_group: 1,
        speed: Speed::joint_pct(50.0),
        axes: [410_000, 5_000, 300_000, 1_800_000, 0, 0, 0, 0],
        tool: 0,
    })
    .unwrap();
    c.wait_idle(Duration::from_secs(3), Duration::from_millis(5))
        .unwrap();
    assert_eq!(
        c.position(false).unwrap().axes[..3],
        [410_000, 5_000, 300_000]
    );
    assert_eq!(c.position(true).unwrap().mm_deg().0, [410.0, 5.0, 300.0]);
}

const SMALL_JOB: &str = "/JOB\r\n//NAME SMALL\r\n//POS\r\n///NPOS 2,0,0,0,0,0\r\n///TOOL 0\r\n\
///POSTYPE BASE\r\n///RECTAN\r\n///RCONF 0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\r\n\
C00000=420.000,10.000,300.000,180.0000,0.0000,0.0000\r\n\
C00001=420.000,10.000,250.000,180.0000,0.0000,0.0000\r\n\
//INST\r\n///DATE 2026/12/12 09:00\r\n///ATTR SC,RW,RJ\r\n////FRAME BASE\r\n///GROUP1 RB1\r\nNOP\r\n\
MOVJ C00000 VJ=50.00\r\nMOVL C00001 V=500.0\r\nDOUT OT#(3) ON\r\nTIMER T=0.10\r\nEND\r\n";

#[test]
fn files_upload_list_download_delete_and_a_job_runs() {
    let e = emulator(
        EmulatorConfig {
            servo: true,
            ..EmulatorConfig::default()
        },
        Faults::default(),
        1.0,
    );
    let mut c = client(&e);
    c.upload("SMALL.JBI", SMALL_JOB.as_bytes()).unwrap();
    assert_eq!(c.files("*.JBI").unwrap(), vec!["SMALL.JBI".to_string()]);
    assert_eq!(c.download("small.jbi").unwrap(), SMALL_JOB.as_bytes());
    c.select_job("SMALL.JBI").unwrap();
    assert_eq!(c.executing_job().unwrap().name, "SMALL");
    c.start_job().unwrap();
    assert!(c.status().unwrap().running());
    assert!(c
        .wait_idle(Duration::from_secs(5), Duration::from_millis(5))
        .unwrap());
    assert_eq!(c.position(true).unwrap().mm_deg().0, [420.0, 10.0, 250.0]);
    // DOUT OT#(3) ON → output byte 1001 bit 2
    assert_eq!(c.read_io(1001).unwrap(), 0b100);
    assert_eq!(e.controller().counters.jobs_finished, 1);
    c.delete("SMALL.JBI").unwrap();
    assert!(c.files("").unwrap().is_empty());
    assert_eq!(code(c.download("SMALL.JBI").unwrap_err()), 0xE2B3);
    assert_eq!(code(c.delete("SMALL.JBI").unwrap_err()), 0xE2B3);
}

#[test]
fn a_multi_block_file_survives_the_exchange_and_bad_jobs_get_syntax_codes() {
    let e = emulator(EmulatorConfig::default(), Faults::default(), 1.0);
    let mut c = client(&e);
    // a job with enough comment lines to need 3+ blocks
    let mut text = SMALL_JOB.replace("NOP\r\n", "NOP\r\n'A COMMENT LINE OF TEXT\r\n");
    for _ in 0..60 {
        text = text.replace("NOP\r\n", "NOP\r\n'ANOTHER COMMENT LINE\r\n");
    }
    assert!(text.len() > 2 * 479, "{}", text.len());
    c.upload("SMALL.JBI", text.as_bytes()).unwrap();
    assert_eq!(c.download("SMALL.JBI").unwrap(), text.as_bytes());
    // missing END: 5130, reported in place of the last block's ACK
    let no_end = SMALL_JOB.replace("END\r\n", "");
    assert_eq!(
        code(c.upload("SMALL.JBI", no_end.as_bytes()).unwrap_err()),
        0x5130
    );
    // name differs from the file name: 4190
    assert_eq!(
        code(c.upload("OTHER.JBI", SMALL_JOB.as_bytes()).unwrap_err()),
        0x4190
    );
    // the good job is still there
    assert_eq!(c.download("SMALL.JBI").unwrap(), text.as_bytes());
    assert!(c.upload("EMPTY.JBI", b"").is_err());
}

#[test]
fn reads_survive_loss_and_duplication_and_writes_are_not_repeated() {
    let faults = Faults {
        drop_pct: 25.0,
        duplicate_pct: 25.0,
        reorder_pct: 10.0,
        delay_ms: 0,
        seed: 7,
    };
    let e = emulator(EmulatorConfig::default(), faults, 1.0);
    let mut c = Client::with_addrs(
        e.robot_addr,
        e.file_addr,
        ClientConfig {
            retries: 8,
            ..fast()
        },
    )
    .unwrap();
    for _ in 0..60 {
        let s = c.status().unwrap();
        assert!(s.remote());
    }
    assert!(c.stats.retries > 0, "{:?}", c.stats);
    assert!(c.stats.stale > 0, "duplicates were dropped: {:?}", c.stats);
    // a file list is a read too
    e.controller()
        .install_job("SMALL.JBI", SMALL_JOB.as_bytes())
        .unwrap();
    for _ in 0..10 {
        assert_eq!(c.files("").unwrap(), vec!["SMALL.JBI".to_string()]);
    }

    // every reply lost: a write times out after exactly one attempt and reached the controller once
    let silent = silent_emulator();
    let mut c = client(&silent);
    let err = c.write_var(3, Value::D(42)).unwrap_err();
    assert!(
        matches!(err, ClientError::Timeout { attempts: 1, .. }),
        "{err}"
    );
    assert_eq!(silent.controller().counters.ok, 1);
    let err = c.read_var(Var::D, 3).unwrap_err();
    assert!(
        matches!(err, ClientError::Timeout { attempts: 5, .. }),
        "{err}"
    );
}

#[test]
fn busy_answers_are_waited_out() {
    let e = emulator(
        EmulatorConfig {
            busy_commands: vec![0x7C],
            busy_times: 2,
            ..EmulatorConfig::default()
        },
        Faults::default(),
        1.0,
    );
    let mut c = client(&e);
    c.write_var(1, Value::D(9)).unwrap();
    assert_eq!(c.stats.busy, 2);
    assert_eq!(c.read_var(Var::D, 1).unwrap(), Value::D(9));
}

#[test]
fn concurrent_clients_do_not_corrupt_the_state() {
    let e = emulator(EmulatorConfig::default(), Faults::default(), 1.0);
    std::thread::scope(|s| {
        for t in 0..4u16 {
            let e = &e;
            s.spawn(move || {
                let mut c = client(e);
                for k in 0..50i32 {
                    let i = t * 20 + (k as u16 % 20);
                    c.write_var(i, Value::D(t as i32 * 1000 + k)).unwrap();
                    assert_eq!(
                        c.read_var(Var::D, i).unwrap(),
                        Value::D(t as i32 * 1000 + k)
                    );
                }
            });
        }
    });
    let mut c = client(&e);
    for t in 0..4 {
        let v = c.read_vars(Var::D, t * 20, 20).unwrap();
        assert!(v
            .iter()
            .all(|v| matches!(v, Value::D(d) if d / 1000 == t as i32)));
    }
}

#[test]
fn a_planned_job_uploads_and_runs_on_the_hp6_model() {
    let plan = cadpath::plan::plan_file(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/cell/cell.toml"
    )))
    .unwrap();
    let text = plan.job.write(cadpath::jbi::Target::Dx100).unwrap();
    let name = format!("{}.JBI", plan.job.name);
    let kin = cadpath::hp6().unwrap();
    // start at the IK solution of the first taught position
    let first = plan.job.positions[0].values;
    let q0 = kin
        .ik(
            &nx100::emulator::robot::pose_from_mm_deg(&first),
            &[0.0, 0.0, 0.0, 0.0, -90f64.to_radians(), 0.0],
        )
        .unwrap();
    let ctl = Controller::new(
        EmulatorConfig {
            servo: true,
            ..EmulatorConfig::default()
        },
        Box::new(ArmRobot::new(kin, q0)),
    );
    let mut sc = ServerConfig::loopback(0, 0);
    sc.time_scale = 20.0;
    let e = Emulator::spawn(ctl, sc).unwrap();
    let mut c = client(&e);
    c.upload(&name, text.as_bytes()).unwrap();
    assert!(c.files("").unwrap().contains(&name));
    c.select_job(&name).unwrap();
    let before = c.position(false).unwrap();
    c.start_job().unwrap();
    let mut moved = false;
    let deadline = std::time::Instant::now() + Duration::from_secs(20);
    while c.status().unwrap().running() {
        moved |= c.position(false).unwrap().axes != before.axes;
        assert!(std::time::Instant::now() < deadline, "job did not finish");
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(moved, "motion visible in position reads");
    assert!(!c.status().unwrap().alarm(), "{:?}", c.alarms().unwrap());
    assert_eq!(e.controller().counters.jobs_finished, 1);
    // it ends at the last taught position
    let last = plan.job.positions.last().unwrap().values;
    let (xyz, _) = c.position(true).unwrap().mm_deg();
    for i in 0..3 {
        assert!((xyz[i] - last[i]).abs() < 0.01, "{xyz:?} vs {last:?}");
    }
}

/// Busy-polling on both sides (`ClientConfig::busy_poll`, `ServerConfig::busy_poll`) answers the
/// same, and a lost reply still times out at the deadline rather than spinning on.
#[test]
fn busy_polling_client_and_emulator_answer_the_same_and_keep_deadlines() {
    let ctl = Controller::new(EmulatorConfig::default(), Box::new(PointRobot::new(HOME)));
    let mut sc = ServerConfig::loopback(0, 0);
    sc.busy_poll = true;
    let e = Emulator::spawn(ctl, sc).unwrap();
    let busy = ClientConfig {
        busy_poll: true,
        ..fast()
    };
    let mut c = Client::with_addrs(e.robot_addr, e.file_addr, busy).unwrap();
    for i in 0..200u16 {
        c.write_var(i % 100, Value::D(i as i32 * 7)).unwrap();
        assert_eq!(c.read_var(Var::D, i % 100).unwrap(), Value::D(i as i32 * 7));
    }
    assert_eq!(c.position(true).unwrap().mm_deg().0, [400.0, 0.0, 300.0]);
    // The file port is served as before (blocking), and the busy client talks to it.
    assert!(c.files("").unwrap().is_empty());
    drop(e);

    // Every reply lost: the busy client gives up at its deadline, attempts counted.
    let silent = silent_emulator();
    let mut c = Client::with_addrs(silent.robot_addr, silent.file_addr, busy).unwrap();
    let t = std::time::Instant::now();
    let err = c.write_var(3, Value::D(42)).unwrap_err();
    assert!(
        matches!(err, ClientError::Timeout { attempts: 1, .. }),
        "{err}"
    );
    // 150 ms timeout; the upper bound allows for this machine's scheduling stalls.
    let waited = t.elapsed();
    assert!(
        waited >= Duration::from_millis(150) && waited < Duration::from_millis(1500),
        "{waited:?}"
    );
}
