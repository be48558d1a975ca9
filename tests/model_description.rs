//! The committed `modelDescription/modelDescription.xml` is what the variable table
//! generates, and the table is consistent with itself and the standard's rules.

use point_mass_impact::fmi::data::InstanceData;
use point_mass_impact::fmi::description::{guid, model_description_xml};
use point_mass_impact::fmi::variables::*;
use std::collections::HashSet;

#[test]
fn committed_xml_is_generated_from_the_table() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/modelDescription/modelDescription.xml"
    );
    let committed = std::fs::read_to_string(path).expect("modelDescription/modelDescription.xml");
    assert!(
        committed == model_description_xml(),
        "modelDescription/modelDescription.xml is stale: regenerate it with `cargo run --bin package_fmu -- --model-description`"
    );
}

#[test]
fn xml_is_well_formed_and_names_every_variable() {
    let xml = model_description_xml();
    let mut reader = quick_xml::Reader::from_str(&xml);
    let mut scalars = 0;
    loop {
        match reader.read_event().expect("well-formed XML") {
            quick_xml::events::Event::Eof => break,
            quick_xml::events::Event::Start(e) if e.name().as_ref() == b"ScalarVariable" => {
                scalars += 1
            }
            _ => {}
        }
    }
    assert_eq!(scalars, VARIABLES.len());
    assert!(xml.contains(&format!("guid=\"{}\"", guid())));
}

#[test]
fn guid_is_a_stable_hash() {
    let g = guid();
    assert_eq!(g, guid());
    assert_eq!(g.len(), 38);
    assert!(g.starts_with('{') && g.ends_with('}'));
    let parts: Vec<&str> = g[1..37].split('-').collect();
    assert_eq!(
        parts.iter().map(|p| p.len()).collect::<Vec<_>>(),
        [8, 4, 4, 4, 12]
    );
}

#[test]
fn table_is_consistent() {
    let mut names = HashSet::new();
    let mut refs = HashSet::new();
    let defaults = InstanceData::default();
    for v in VARIABLES {
        assert!(names.insert(v.name), "duplicate name {}", v.name);
        assert!(
            refs.insert((v.vr, v.base_type())),
            "duplicate value reference {}",
            v.vr
        );
        assert_eq!(find(v.base_type(), v.vr).map(|f| f.name), Some(v.name));
        // Starts lie in their ranges.
        if let (Some(r), Access::Real { get, .. }) = (v.range, v.access) {
            assert!(
                r.contains(get(&defaults)),
                "{} start outside {}",
                v.name,
                r.text()
            );
        }
        // The standard's combinations: parameters and inputs have no initial attribute,
        // calculated parameters are calculated, outputs exact or calculated.
        match v.causality {
            Causality::Parameter | Causality::Input | Causality::Independent => {
                assert_eq!(v.initial, None)
            }
            Causality::CalculatedParameter => assert_eq!(v.initial, Some(Initial::Calculated)),
            Causality::Output => assert!(v.initial.is_some()),
        }
        if v.causality == Causality::Parameter || v.causality == Causality::CalculatedParameter {
            assert_eq!(v.variability, Variability::Fixed);
        }
        if matches!(
            v.access,
            Access::Boolean { .. }
                | Access::Integer { .. }
                | Access::Str { .. }
                | Access::Enumeration { .. }
        ) {
            assert_ne!(
                v.variability,
                Variability::Continuous,
                "{}: only Reals are continuous",
                v.name
            );
        }
    }
}

/// The variables the issue asks for (the table may have more).
const ISSUE_VARIABLES: &[&str] = &[
    "m",
    "k_n",
    "k_t",
    "R_en",
    "zeta_t",
    "tangential_damping",
    "R_et_target",
    "phi",
    "g",
    "theta",
    "separation",
    "integrator",
    "dt_explicit",
    "x1",
    "x3",
    "v1",
    "v3",
    "F1_ext",
    "F3_ext",
    "contact",
    "sliding",
    "F_n",
    "F_t",
    "e_n",
    "d_n",
    "e_t",
    "d_t",
    "n_impacts",
    "R_en_last",
    "R_et_last",
    "alpha_1_last",
    "alpha_2_last",
    "t_c_last",
    "E_dissipated",
    "zeta_n",
    "zeta_t_used",
    "eta_n",
    "eta_t",
    "t_c",
    "w",
    "R_et_stick",
    "f_22",
    "region",
];

#[test]
fn the_issues_variables_are_in_the_table() {
    for name in ISSUE_VARIABLES {
        assert!(
            VARIABLES.iter().any(|v| v.name == *name),
            "the issue's variable {name} is in the table"
        );
    }
}

/// fmi2Instantiate compares with the GUID read at compile time from the committed file;
/// it must be the table's.
#[test]
fn the_compile_time_guid_is_the_tables() {
    assert_eq!(
        point_mass_impact::fmi::description::COMMITTED_GUID,
        point_mass_impact::fmi::description::guid()
    );
}

/// The committed FMI 3.0 description is what the same table generates, with the same
/// hash as its instantiationToken.
#[test]
fn committed_fmi3_xml_is_generated_from_the_same_table() {
    use point_mass_impact::fmi::description3;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/modelDescription/fmi3/modelDescription.xml"
    );
    let committed =
        std::fs::read_to_string(path).expect("modelDescription/fmi3/modelDescription.xml");
    assert!(
        committed == description3::model_description_xml(),
        "modelDescription/fmi3/modelDescription.xml is stale: regenerate it with `cargo run --bin package_fmu -- --model-description`"
    );
    assert_eq!(
        point_mass_impact::fmi::description::COMMITTED_INSTANTIATION_TOKEN,
        guid()
    );
    assert!(committed.contains(&format!("instantiationToken=\"{}\"", guid())));
}

/// Every variable of the table is one FMI 3.0 element of its type, with the same value
/// reference, causality and start as in FMI 2.0; FMI 3.0 value references are unique
/// over all types.
#[test]
fn fmi3_xml_names_every_variable_with_its_fmi3_type() {
    use point_mass_impact::fmi::description3;
    let xml = description3::model_description_xml();
    let mut reader = quick_xml::Reader::from_str(&xml);
    let mut seen = Vec::new();
    let mut in_variables = false;
    loop {
        match reader.read_event().expect("well-formed XML") {
            quick_xml::events::Event::Eof => break,
            quick_xml::events::Event::Start(e) if e.name().as_ref() == b"ModelVariables" => {
                in_variables = true
            }
            quick_xml::events::Event::End(e) if e.name().as_ref() == b"ModelVariables" => {
                in_variables = false
            }
            quick_xml::events::Event::Empty(e) | quick_xml::events::Event::Start(e)
                if in_variables =>
            {
                let tag = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                if tag == "Start" {
                    continue;
                }
                let attr = |k: &[u8]| {
                    e.attributes()
                        .map(|a| a.unwrap())
                        .find(|a| a.key.as_ref() == k)
                        .map(|a| String::from_utf8(a.value.to_vec()).unwrap())
                };
                seen.push((
                    tag,
                    attr(b"name").unwrap(),
                    attr(b"valueReference").unwrap().parse::<u32>().unwrap(),
                    attr(b"causality").unwrap(),
                ));
            }
            _ => {}
        }
    }
    assert_eq!(seen.len(), VARIABLES.len());
    let mut vrs = HashSet::new();
    for ((tag, name, vr, causality), v) in seen.iter().zip(VARIABLES) {
        let expected = match v.access {
            Access::Real { .. } => "Float64",
            Access::Integer { .. } => "Int32",
            Access::Enumeration { .. } => "Enumeration",
            Access::Boolean { .. } => "Boolean",
            Access::Str { .. } => "String",
        };
        assert_eq!(tag, expected, "{name}");
        assert_eq!((name.as_str(), *vr), (v.name, v.vr));
        assert_eq!(causality, v.causality_name());
        assert!(vrs.insert(*vr), "value reference {vr} is used twice");
    }
    assert_eq!(
        seen.iter().filter(|s| s.3 == "independent").count(),
        1,
        "exactly one independent variable (time)"
    );
}

/// The per-step read (`real_read`, a load for the states) gives what each Real variable's
/// `get` gives, bit for bit, for a model away from its start, and nothing for a reference
/// that is not a Real; the stored ones are exactly the state's x1, x3, v1, v3.
#[test]
fn the_per_step_read_is_each_real_variables_get() {
    let mut data = InstanceData::default();
    let mut state = *data.model.state();
    state.position = [1.25, -3.5e-3];
    state.velocity = [-7.0, 0.125];
    state.time = 0.5;
    data.model.set_state(state);
    let mut stored = Vec::new();
    for v in VARIABLES {
        match v.access {
            Access::Real {
                get, stored: place, ..
            } => {
                let read = real_read(v.vr).expect("a Real has a read");
                assert_eq!(
                    read.read(&data).to_bits(),
                    get(&data).to_bits(),
                    "{}",
                    v.name
                );
                if place.is_some() {
                    stored.push((v.name, read.read(&data)));
                }
            }
            _ => {
                let real = VARIABLES
                    .iter()
                    .any(|r| r.vr == v.vr && r.base_type() == BaseType::Real);
                assert_eq!(real_read(v.vr).is_some(), real, "{}", v.name);
            }
        }
    }
    assert_eq!(
        stored,
        [("x1", 1.25), ("x3", -3.5e-3), ("v1", -7.0), ("v3", 0.125)]
    );
    assert!(real_read(u32::MAX).is_none() && real_read(127).is_none());
}
