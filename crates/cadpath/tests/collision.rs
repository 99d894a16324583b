//! The collision check (a BVH of every place a solid occupies, samples streamed) against a dense
//! check written here: every sample at 100 Hz against every obstacle and every standing part,
//! shapes built from the cell file's parts, where each part stands read from the trajectory's
//! segment labels (`grip NAME` … `release NAME`) and the plan's pairing — not from the
//! planner's own records. Same verdict, same first collision, on the shipped example and on
//! generated cells with and without real collisions.

use std::f64::consts::{FRAC_PI_2, PI};

use cadpath::generate::GridCell;
use cadpath::plan::{plan, plan_unchecked, CellSpec, PartSpec, Plan, Shape};
use cadpath::{CadError, Kinematics, Pose};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use parry3d::math::{Pose as PPose, Rotation, Vector};
use parry3d::query::intersection_test;
use parry3d::shape::{Capsule, Cuboid, Cylinder, Shape as PShape};

const SHRINK_M: f64 = 0.002;

fn pose_of(p: &PartSpec) -> Pose {
    let r = p.rpy_deg.map(f64::to_radians);
    Pose::from_parts(
        Translation3::new(p.xyz_m[0], p.xyz_m[1], p.xyz_m[2]),
        UnitQuaternion::from_euler_angles(r[0], r[1], r[2]),
    )
}

fn parry(p: &Pose) -> PPose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    PPose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w).normalize(),
    )
}

/// A part's shrunk solid with its bottom centre at `bottom`.
fn shape_at(shape: &Shape, bottom: &Pose) -> Option<(Box<dyn PShape>, PPose)> {
    match *shape {
        Shape::Box { size_m } => {
            let he = size_m.map(|s| (0.5 * s - SHRINK_M).max(1e-4));
            let centre = bottom * Pose::translation(0.0, 0.0, 0.5 * size_m[2]);
            Some((
                Box::new(Cuboid::new(Vector::new(he[0], he[1], he[2]))),
                parry(&centre),
            ))
        }
        Shape::Cylinder { radius_m, height_m } => {
            // parry's cylinder axis is its Y: turned onto the part's Z.
            let centre = bottom
                * Pose::translation(0.0, 0.0, 0.5 * height_m)
                * Pose::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
                );
            Some((
                Box::new(Cylinder::new(
                    (0.5 * height_m - SHRINK_M).max(1e-4),
                    (radius_m - SHRINK_M).max(1e-4),
                )),
                parry(&centre),
            ))
        }
        Shape::Frame => None,
    }
}

fn height(shape: &Shape) -> f64 {
    match shape {
        Shape::Box { size_m } => size_m[2],
        Shape::Cylinder { height_m, .. } => *height_m,
        Shape::Frame => 0.0,
    }
}

/// (segment, time, moving, obstacle) of the first collision the dense check finds.
type Verdict = Option<(usize, f64, String, String)>;

fn dense(spec: &CellSpec, plan: &Plan, kin: &Kinematics) -> Verdict {
    let part = |name: &str| spec.part.iter().find(|p| p.name == name).unwrap();
    let obstacles: Vec<&PartSpec> = spec
        .part
        .iter()
        .filter(|p| p.name.starts_with("table") || p.name.starts_with("obstacle"))
        .filter(|p| !matches!(p.shape, Shape::Frame))
        .collect();
    let picks: Vec<(&PartSpec, Pose)> = plan
        .parts
        .iter()
        .map(|pp| (part(&pp.name), pose_of(part(&pp.target))))
        .collect();
    let labels: Vec<&str> = plan
        .trajectory
        .segments
        .iter()
        .map(|s| s.label.as_str())
        .collect();
    let grip = |name: &str| labels.iter().position(|l| *l == format!("grip {name}"));
    let release = |name: &str| labels.iter().position(|l| *l == format!("release {name}"));
    let tool_r = spec.robot.tool_radius_m;
    let tool = Capsule::new(
        Vector::new(0.0, 0.0, -spec.robot.tcp_z_m),
        Vector::new(0.0, 0.0, -0.005 - tool_r),
        tool_r,
    );
    for s in plan.trajectory.sample(kin, 100.0).unwrap() {
        let mut movers: Vec<(String, Box<dyn PShape>, PPose)> =
            vec![("tool".into(), Box::new(tool), parry(&s.tcp))];
        let mut fixed: Vec<(String, Box<dyn PShape>, PPose)> = Vec::new();
        for o in &obstacles {
            if let Some((sh, p)) = shape_at(&o.shape, &pose_of(o)) {
                fixed.push((o.name.clone(), sh, p));
            }
        }
        for (p, target) in &picks {
            let (g, r) = (grip(&p.name).unwrap(), release(&p.name).unwrap());
            if s.segment < g {
                let (sh, at) = shape_at(&p.shape, &pose_of(p)).unwrap();
                fixed.push((p.name.clone(), sh, at));
            } else if s.segment >= r {
                let (sh, at) = shape_at(&p.shape, target).unwrap();
                fixed.push((p.name.clone(), sh, at));
            } else {
                // Carried: hanging under the TCP, its top at the TCP, upside down.
                let bottom = s.tcp
                    * Pose::from_parts(
                        Translation3::identity(),
                        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI),
                    )
                    * Pose::translation(0.0, 0.0, -height(&p.shape));
                let (sh, at) = shape_at(&p.shape, &bottom).unwrap();
                movers.push((format!("held {}", p.name), sh, at));
            }
        }
        for (mname, msh, mpose) in &movers {
            for (fname, fsh, fpose) in &fixed {
                let hit = intersection_test(mpose, msh.as_ref(), fpose, fsh.as_ref())
                    .is_ok_and(|r| r.intersecting);
                if hit {
                    return Some((s.segment, s.t_s, mname.clone(), fname.clone()));
                }
            }
        }
    }
    None
}

/// The verdict of `plan` (the project's check) and of the dense check here, on `spec`.
fn both(spec: &CellSpec, kin: &Kinematics) -> (Verdict, Verdict) {
    let unchecked = plan_unchecked(spec, kin).unwrap();
    let reference = dense(spec, &unchecked, kin);
    let project = match plan(spec, kin) {
        Ok(_) => None,
        Err(CadError::Collision {
            segment,
            time_s,
            moving,
            obstacle,
            ..
        }) => Some((segment, time_s, moving, obstacle)),
        Err(e) => panic!("planning failed otherwise: {e}"),
    };
    (project, reference)
}

fn example_spec() -> CellSpec {
    let cell = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cell");
    let mut spec: CellSpec =
        toml::from_str(&std::fs::read_to_string(cell.join("cell.toml")).unwrap()).unwrap();
    let nodes = cadpath::assembly::load(
        &cell.join("cell.gltf"),
        spec.up_axis.unwrap_or_default(),
        1.0,
    )
    .unwrap();
    spec.part = cadpath::plan::parts_from_assembly(&nodes);
    spec
}

#[test]
fn the_shipped_example_is_collision_free_by_both_checks() {
    let kin = cadpath::hp6().unwrap();
    let spec = example_spec();
    // The example's obstacles are `table` and `fixture*`: the dense check's filter takes
    // `table*`/`obstacle*`, so rename the fixture for it.
    let mut spec = spec;
    for p in &mut spec.part {
        if p.name.starts_with("fixture") {
            p.name = format!("obstacle_{}", p.name);
        }
    }
    spec.roles.obstacles = vec!["table".into(), "obstacle*".into()];
    let (project, reference) = both(&spec, &kin);
    assert_eq!(project, None);
    assert_eq!(reference, None);
}

#[test]
fn generated_cells_get_the_dense_checks_verdict() {
    let kin = cadpath::hp6().unwrap();
    for n in [1, 4, 12] {
        let (project, reference) = both(
            &GridCell {
                parts: n,
                wall: false,
            }
            .spec(),
            &kin,
        );
        assert_eq!(project, reference, "{n} parts");
        assert_eq!(project, None, "{n} parts");
    }
}

#[test]
fn a_wall_across_the_table_is_found_where_the_dense_check_finds_it() {
    let kin = cadpath::hp6().unwrap();
    let (project, reference) = both(
        &GridCell {
            parts: 6,
            wall: true,
        }
        .spec(),
        &kin,
    );
    assert_eq!(project, reference);
    let (_, _, _, obstacle) = project.expect("the wall is in the way");
    assert_eq!(obstacle, "obstacle_wall");
}

#[test]
fn a_part_placed_onto_a_placed_part_and_a_tall_standing_part_are_found() {
    let kin = cadpath::hp6().unwrap();
    // Two targets at one spot: the second part is set down into the first.
    let mut stacked = GridCell {
        parts: 4,
        wall: false,
    }
    .spec();
    let first = stacked
        .part
        .iter()
        .find(|p| p.name == "target0")
        .unwrap()
        .xyz_m;
    stacked
        .part
        .iter_mut()
        .find(|p| p.name == "target1")
        .unwrap()
        .xyz_m = first;
    let (project, reference) = both(&stacked, &kin);
    assert_eq!(project, reference);
    let (_, _, moving, obstacle) = project.expect("the second part meets the first");
    assert_eq!((moving.as_str(), obstacle.as_str()), ("held cup1", "cup0"));

    // The last part to be picked, taller than the transfer height, standing between the grids:
    // the earlier transfers run into it.
    let mut tall = GridCell {
        parts: 4,
        wall: false,
    }
    .spec();
    for p in &mut tall.part {
        if p.name == "cup3" {
            p.shape = Shape::Cylinder {
                radius_m: 0.03,
                height_m: 0.6,
            };
            p.xyz_m = [0.44, 0.0, 0.2];
        }
    }
    let (project, reference) = both(&tall, &kin);
    assert_eq!(project, reference);
    let (_, _, _, obstacle) = project.expect("the tall part is in the way");
    assert_eq!(obstacle, "cup3");
}
