//! The crates' layering, as ARCHITECTURE.md states it, checked against Cargo's own resolution
//! of the workspace (`cargo metadata`): what each crate must never depend on, directly or
//! through another crate. Dev-dependencies do not count (a test may link anything).

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

use serde_json::Value;

/// Package name → the names of every package it depends on, transitively, through normal and
/// build dependencies; and the same for direct dependencies only.
fn closures() -> (BTreeMap<String, BTreeSet<String>>, BTreeMap<String, BTreeSet<String>>) {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--locked", "--offline"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run cargo metadata");
    assert!(out.status.success(), "cargo metadata: {}", String::from_utf8_lossy(&out.stderr));
    let meta: Value = serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON");
    let name_of: BTreeMap<&str, &str> = meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["id"].as_str().unwrap(), p["name"].as_str().unwrap()))
        .collect();
    let mut direct: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for node in meta["resolve"]["nodes"].as_array().unwrap() {
        let deps = node["deps"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|d| d["dep_kinds"].as_array().unwrap().iter().any(|k| k["kind"].as_str() != Some("dev")))
            .map(|d| d["pkg"].as_str().unwrap())
            .collect();
        direct.insert(node["id"].as_str().unwrap(), deps);
    }
    let mut out = BTreeMap::new();
    let mut first = BTreeMap::new();
    for (&id, &name) in &name_of {
        let direct_names = direct.get(id).map(Vec::as_slice).unwrap_or_default().iter().map(|d| name_of[d].to_string()).collect();
        first.insert(name.to_string(), direct_names);
        let mut seen = BTreeSet::new();
        let mut stack = vec![id];
        while let Some(p) = stack.pop() {
            for &d in direct.get(p).map(Vec::as_slice).unwrap_or_default() {
                if seen.insert(d) {
                    stack.push(d);
                }
            }
        }
        out.insert(name.to_string(), seen.into_iter().map(|d| name_of[d].to_string()).collect());
    }
    (out, first)
}

/// `krate` depends on none of `forbidden`.
fn check(all: &BTreeMap<String, BTreeSet<String>>, krate: &str, forbidden: &[&str]) -> Vec<String> {
    let deps = all.get(krate).unwrap_or_else(|| panic!("no package {krate} in the workspace"));
    forbidden.iter().filter(|f| deps.contains(**f)).map(|f| format!("{krate} depends on {f}")).collect()
}

#[test]
fn each_crate_depends_on_nothing_its_layer_forbids() {
    let (all, direct) = closures();
    let stacks = ["tokio", "zenoh", "rerun", "rapier2d"];
    let services = ["bus", "recording", "inference", "inferd", "robot-sim", "huddle"];
    let mut broken = Vec::new();
    // protocol: wire formats, nothing else of huddle's, no runtime.
    broken.extend(check(&all, "protocol", &[&stacks[..], &services[..], &["validator", "mission"]].concat()));
    // The validator speaks PDDL only; the mission binds vocabulary to it.
    broken.extend(check(&all, "validator", &[&stacks[..], &services[..], &["mission"]].concat()));
    broken.extend(check(&all, "mission", &[&stacks[..], &services[..]].concat()));
    // inference computes: no bus, no recording, no async runtime, no physics.
    broken.extend(check(&all, "inference", &[&stacks[..], &["bus", "recording", "inferd", "robot-sim", "huddle"]].concat()));
    // The tagger reads a mission's words: nothing of the model, the bus or the recording,
    // and nothing that runs.
    broken.extend(check(&all, "tagger", &[&stacks[..], &services[..], &["rand"]].concat()));
    broken.extend(check(&direct, "tagger", &["validator"]));
    // Neither service depends on the other; only `huddle` (the demo) holds both.
    broken.extend(check(&all, "inferd", &["robot-sim", "rapier2d", "huddle"]));
    broken.extend(check(&all, "robot-sim", &["inference", "inferd", "huddle"]));
    broken.extend(check(&all, "bus", &["rerun", "rapier2d", "recording", "inference", "inferd", "robot-sim"]));
    broken.extend(check(&all, "recording", &["zenoh", "rapier2d", "bus", "inference", "inferd", "robot-sim"]));
    // The Rerun SDK directly from `recording` only; every other crate logs through it.
    for krate in ["protocol", "validator", "mission", "inference", "tagger", "inferd", "robot-sim", "huddle", "bus"] {
        broken.extend(check(&direct, krate, &["re_sdk", "re_sdk_types", "rerun"]));
    }
    assert!(broken.is_empty(), "layering broken (see ARCHITECTURE.md):\n{}", broken.join("\n"));
    // And the check itself can see a dependency: the demo holds both services.
    assert!(check(&all, "huddle", &["inferd", "robot-sim", "zenoh"]).len() == 3, "cargo metadata resolved no dependencies");
}
