//! The stepping order of a fixed-step master, derived from variable-level dependencies.
//!
//! Nodes are connected outputs ("get") and connected inputs ("set"). Edges: a connection runs from
//! its output to its input; inside an FMU an input precedes every output that depends on it
//! directly (ModelStructure `dependencies`; an absent attribute means "all inputs"). A topological
//! order of this graph is the order of the get/set calls at each communication point; a cycle is
//! an algebraic loop and is reported with its variables. Ready nodes are emitted in rounds, and the
//! calls of one round are grouped per instance, so that e.g. all plant outputs are read with one
//! fmi2GetReal.

use std::collections::BTreeMap;

use anyhow::{Result, bail};

use crate::fmu::{ModelDescription, VarType};

/// A resolved connection: (instance, variable index) → (instance, variable index).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Link {
    pub from: (usize, usize),
    pub to: (usize, usize),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    Get,
    Set,
}

/// One batched FMI call of the per-step exchange.
#[derive(Debug, Clone, PartialEq)]
pub struct Exchange {
    pub direction: Direction,
    pub instance: usize,
    /// Real, Integer or Boolean (Enumeration travels as Integer).
    pub api: VarType,
    pub vrs: Vec<u32>,
    /// Value slots: for a Get the slots written, for a Set the slots read.
    pub slots: Vec<usize>,
    /// Variable names, for messages.
    pub names: Vec<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Node {
    Out(usize, usize),
    In(usize, usize),
}

/// Compute the exchange sequence. `instances` are (name, model description); returns the
/// exchanges and the number of value slots (one per distinct connected output).
pub fn exchange_order(
    instances: &[(&str, &ModelDescription)],
    links: &[Link],
) -> Result<(Vec<Exchange>, usize)> {
    // Nodes and edges.
    let mut succ: BTreeMap<Node, Vec<Node>> = BTreeMap::new();
    let mut indeg: BTreeMap<Node, usize> = BTreeMap::new();
    let add_node = |n: Node, indeg: &mut BTreeMap<Node, usize>| {
        indeg.entry(n).or_insert(0);
    };
    for l in links {
        add_node(Node::Out(l.from.0, l.from.1), &mut indeg);
        add_node(Node::In(l.to.0, l.to.1), &mut indeg);
    }
    let mut edges: Vec<(Node, Node)> = links
        .iter()
        .map(|l| (Node::Out(l.from.0, l.from.1), Node::In(l.to.0, l.to.1)))
        .collect();
    let nodes: Vec<Node> = indeg.keys().copied().collect();
    for &n in &nodes {
        let Node::Out(i, o) = n else { continue };
        let md = instances[i].1;
        let deps = md
            .outputs
            .iter()
            .find(|d| d.variable == o)
            .and_then(|d| d.dependencies.as_ref());
        for &m in &nodes {
            let Node::In(j, inp) = m else { continue };
            if j != i {
                continue;
            }
            let depends = match deps {
                Some(list) => list.contains(&inp),
                None => true, // not declared: may depend on every input
            };
            if depends {
                edges.push((m, n));
            }
        }
    }
    for &(a, b) in &edges {
        succ.entry(a).or_default().push(b);
        *indeg.get_mut(&b).expect("node registered") += 1;
    }

    // The slot of each output node, in emission order.
    let mut slot_of: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let mut exchanges = Vec::new();
    let mut remaining = indeg.clone();
    loop {
        let ready: Vec<Node> = remaining
            .iter()
            .filter(|&(_, &d)| d == 0)
            .map(|(&n, _)| n)
            .collect();
        if ready.is_empty() {
            break;
        }
        for n in &ready {
            remaining.remove(n);
        }
        // Gets then sets, grouped by (instance, api), in instance order.
        let mut groups: BTreeMap<(u8, usize, u8), Exchange> = BTreeMap::new();
        for &n in &ready {
            let (dir, inst, var) = match n {
                Node::Out(i, v) => (Direction::Get, i, v),
                Node::In(i, v) => (Direction::Set, i, v),
            };
            let sv = &instances[inst].1.variables[var];
            let api = sv.var_type.api();
            if api == VarType::String {
                bail!(
                    "\"{}.{}\" is a String: String connections are not supported",
                    instances[inst].0,
                    sv.name
                );
            }
            let key = (if dir == Direction::Get { 0 } else { 1 }, inst, api as u8);
            let ex = groups.entry(key).or_insert_with(|| Exchange {
                direction: dir,
                instance: inst,
                api,
                vrs: vec![],
                slots: vec![],
                names: vec![],
            });
            let slot = match n {
                Node::Out(i, v) => {
                    let next = slot_of.len();
                    *slot_of.entry((i, v)).or_insert(next)
                }
                Node::In(i, v) => {
                    let l = links
                        .iter()
                        .find(|l| l.to == (i, v))
                        .expect("input node comes from a link");
                    slot_of[&l.from]
                }
            };
            ex.vrs.push(sv.value_reference);
            ex.slots.push(slot);
            ex.names.push(sv.name.clone());
        }
        exchanges.extend(groups.into_values());
        for n in &ready {
            for s in succ.get(n).into_iter().flatten() {
                if let Some(d) = remaining.get_mut(s) {
                    *d -= 1;
                }
            }
        }
    }
    if !remaining.is_empty() {
        let cycle = find_cycle(&remaining, &succ);
        let name = |n: &Node| {
            let (i, v) = match n {
                Node::Out(i, v) | Node::In(i, v) => (*i, *v),
            };
            format!("{}.{}", instances[i].0, instances[i].1.variables[v].name)
        };
        let path: Vec<String> = cycle.iter().map(name).collect();
        bail!(
            "algebraic loop: {} (each output depends directly on the next input; break it with a delay or \
             declare the dependencies correctly in ModelStructure)",
            path.join(" → ")
        );
    }
    Ok((exchanges, slot_of.len()))
}

/// A cycle within the unprocessed nodes, along the edges and starting (and ending) at its smallest
/// node. Every unprocessed node has an unprocessed predecessor (its in-degree never reached zero),
/// so walking predecessors must close a cycle; walking successors need not (a node fed by a loop
/// may lead out of it, to nodes that lead nowhere).
fn find_cycle(remaining: &BTreeMap<Node, usize>, succ: &BTreeMap<Node, Vec<Node>>) -> Vec<Node> {
    let pred = |n: Node| {
        *remaining
            .keys()
            .find(|m| succ.get(m).is_some_and(|s| s.contains(&n)))
            .expect("a node left over by Kahn's algorithm has a predecessor in the leftover set")
    };
    let mut back = vec![*remaining.keys().next().expect("non-empty")];
    loop {
        let prev = pred(*back.last().expect("non-empty"));
        if let Some(pos) = back.iter().position(|&p| p == prev) {
            // back[pos..] runs against the edges, from `prev` back to `prev`.
            let mut cyc: Vec<Node> = back[pos..].iter().rev().copied().collect();
            let first = cyc
                .iter()
                .enumerate()
                .min_by_key(|(_, n)| **n)
                .expect("non-empty")
                .0;
            cyc.rotate_left(first);
            cyc.push(cyc[0]);
            return cyc;
        }
        back.push(prev);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// A model description with the given inputs and outputs; `deps[k]` lists the input names
    /// output k depends on (`None` = attribute absent).
    fn md(name: &str, inputs: &[&str], outputs: &[(&str, Option<&[&str]>)]) -> ModelDescription {
        let mut vars = String::new();
        let mut idx = 1;
        let mut index = std::collections::HashMap::new();
        for i in inputs {
            vars += &format!(
                r#"<ScalarVariable name="{i}" valueReference="{idx}" causality="input"><Real start="0"/></ScalarVariable>"#
            );
            index.insert(i.to_string(), idx);
            idx += 1;
        }
        let mut structure = String::new();
        for (o, deps) in outputs {
            vars += &format!(
                r#"<ScalarVariable name="{o}" valueReference="{idx}" causality="output"><Real/></ScalarVariable>"#
            );
            let d = match deps {
                None => String::new(),
                Some(list) => {
                    format!(
                        r#" dependencies="{}""#,
                        list.iter()
                            .map(|n| index[*n].to_string())
                            .collect::<Vec<_>>()
                            .join(" ")
                    )
                }
            };
            structure += &format!(r#"<Unknown index="{idx}"{d}/>"#);
            idx += 1;
        }
        let text = format!(
            r#"<fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="g"><CoSimulation modelIdentifier="{name}"/>
            <ModelVariables>{vars}</ModelVariables><ModelStructure><Outputs>{structure}</Outputs></ModelStructure></fmiModelDescription>"#
        );
        ModelDescription::parse(Path::new("t.xml"), &text).unwrap()
    }

    fn link(a: &[(&str, &ModelDescription)], from: (usize, &str), to: (usize, &str)) -> Link {
        Link {
            from: (from.0, a[from.0].1.index_of(from.1).unwrap()),
            to: (to.0, a[to.0].1.index_of(to.1).unwrap()),
        }
    }

    #[test]
    fn closed_loop_follows_spec_protocol() {
        let plant = md(
            "plant",
            &["pump_speed_cmd", "payload_force"],
            &[
                ("theta_meas", Some(&[])),
                ("p1_meas", Some(&[])),
                ("p2_meas", Some(&[])),
                ("zeta4", Some(&["pump_speed_cmd", "payload_force"])),
            ],
        );
        let ctrl = md(
            "controller",
            &["theta_meas", "p1_meas", "p2_meas"],
            &[("pump_speed_cmd", Some(&["theta_meas", "p1_meas", "p2_meas"]))],
        );
        let inst = [("plant", &plant), ("controller", &ctrl)];
        let links = vec![
            link(&inst, (0, "theta_meas"), (1, "theta_meas")),
            link(&inst, (0, "p1_meas"), (1, "p1_meas")),
            link(&inst, (0, "p2_meas"), (1, "p2_meas")),
            link(&inst, (1, "pump_speed_cmd"), (0, "pump_speed_cmd")),
        ];
        let (ex, slots) = exchange_order(&inst, &links).unwrap();
        assert_eq!(slots, 4);
        let summary: Vec<(Direction, usize, Vec<&str>)> = ex
            .iter()
            .map(|e| {
                (
                    e.direction,
                    e.instance,
                    e.names.iter().map(String::as_str).collect(),
                )
            })
            .collect();
        assert_eq!(
            summary,
            vec![
                (Direction::Get, 0, vec!["theta_meas", "p1_meas", "p2_meas"]),
                (Direction::Set, 1, vec!["theta_meas", "p1_meas", "p2_meas"]),
                (Direction::Get, 1, vec!["pump_speed_cmd"]),
                (Direction::Set, 0, vec!["pump_speed_cmd"]),
            ]
        );
        // Sets read the slots the gets wrote.
        assert_eq!(ex[1].slots, ex[0].slots);
        assert_eq!(ex[3].slots, ex[2].slots);
    }

    #[test]
    fn feedthrough_both_ways_is_an_algebraic_loop_named() {
        let a = md("a", &["u"], &[("y", Some(&["u"]))]);
        let b = md("b", &["u"], &[("y", None)]); // absent = depends on all inputs
        let inst = [("a", &a), ("b", &b)];
        let links = vec![link(&inst, (0, "y"), (1, "u")), link(&inst, (1, "y"), (0, "u"))];
        let e = exchange_order(&inst, &links).unwrap_err().to_string();
        assert!(e.starts_with("algebraic loop:"), "{e}");
        for v in ["a.y", "b.u", "b.y", "a.u"] {
            assert!(e.contains(v), "{e}");
        }
    }

    #[test]
    fn a_loop_upstream_of_other_blocked_variables_is_still_named() {
        // The loop a ↔ b also blocks `sink` and `end`, which come first in the node order and
        // lead out of the loop, not back into it.
        let sink = md("sink", &["u"], &[("y", Some(&["u"]))]);
        let a = md("a", &["u"], &[("y", Some(&["u"]))]);
        let b = md("b", &["u"], &[("y", None)]);
        let end = md("end", &["u"], &[]);
        let inst = [("sink", &sink), ("a", &a), ("b", &b), ("end", &end)];
        let links = vec![
            link(&inst, (1, "y"), (2, "u")),
            link(&inst, (2, "y"), (1, "u")),
            link(&inst, (1, "y"), (0, "u")),
            link(&inst, (0, "y"), (3, "u")),
        ];
        let e = exchange_order(&inst, &links).unwrap_err().to_string();
        assert!(
            e.starts_with("algebraic loop: a.y → b.u → b.y → a.u → a.y ("),
            "only the loop, along its edges, from its first variable: {e}"
        );
    }

    #[test]
    fn no_feedthrough_no_loop() {
        let a = md("a", &["u"], &[("y", Some(&[]))]);
        let b = md("b", &["u"], &[("y", Some(&[]))]);
        let inst = [("a", &a), ("b", &b)];
        let links = vec![link(&inst, (0, "y"), (1, "u")), link(&inst, (1, "y"), (0, "u"))];
        let (ex, _) = exchange_order(&inst, &links).unwrap();
        // Both outputs are read in the first round, before any input is set.
        assert!(ex[..2].iter().all(|e| e.direction == Direction::Get));
        assert!(ex[2..].iter().all(|e| e.direction == Direction::Set));
    }
}
