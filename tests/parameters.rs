//! The parameter ranges are stated once, in the variable table: the table's bounds are
//! the committed model description's, the model's physical check accepts exactly what
//! the table accepts, the model refuses in its own words, and the FMU names its variable
//! and the table's range.

use point_mass_impact::fmi::checks::check_parameters;
use point_mass_impact::fmi::data::InstanceData;
use point_mass_impact::fmi::variables::{self, Access, Causality, VARIABLES, Variable};
use point_mass_impact::model::params::{Quantity, Violation, value_text};
use point_mass_impact::model::*;
use std::collections::HashMap;
use std::f64::consts::FRAC_PI_2;

/// `min`/`max` of every Real in the committed FMI 2.0 model description, by name.
fn committed_bounds() -> HashMap<String, (Option<f64>, Option<f64>)> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/modelDescription/modelDescription.xml"
    );
    let xml = std::fs::read_to_string(path).expect("the committed model description");
    let mut reader = quick_xml::Reader::from_str(&xml);
    let (mut name, mut bounds) = (String::new(), HashMap::new());
    loop {
        let e = match reader.read_event().expect("well-formed XML") {
            quick_xml::events::Event::Eof => return bounds,
            quick_xml::events::Event::Start(e) | quick_xml::events::Event::Empty(e) => e,
            _ => continue,
        };
        let attr = |key: &[u8]| {
            e.attributes()
                .flatten()
                .find(|a| a.key.as_ref() == key)
                .map(|a| String::from_utf8(a.value.into_owned()).expect("UTF-8"))
        };
        match e.name().as_ref() {
            b"ScalarVariable" => name = attr(b"name").expect("a name"),
            b"Real" => {
                let num = |key| attr(key).map(|v| v.parse::<f64>().expect("a number"));
                bounds.insert(name.clone(), (num(b"min"), num(b"max")));
            }
            _ => {}
        }
    }
}

/// The Real parameters of the table with the quantity each carries.
fn real_parameters() -> Vec<(&'static Variable, Quantity)> {
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter && matches!(v.access, Access::Real { .. }))
        .map(|v| (v, v.quantity.expect("a Real parameter carries a quantity")))
        .collect()
}

/// Values at, just inside and just outside each bound, and the non-finite ones.
fn probes(min: f64, max: f64) -> Vec<f64> {
    let mut out = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    for b in [min, max].into_iter().filter(|b| b.is_finite()) {
        out.extend([b, b.next_down(), b.next_up(), b - 0.5, b + 0.5]);
    }
    out
}

#[test]
fn defaults_are_valid_and_are_the_fig_6_case() {
    let p = Parameters::default();
    p.validate().unwrap();
    assert!((formulas::damping_ratio_from_restitution(p.normal_restitution) - 0.75).abs() < 1e-14);
    assert_eq!(p.tangential_damping_ratio, 0.15);
    assert_eq!(p.tangential_stiffness, p.normal_stiffness);
    assert_eq!(p.friction_angle, FRAC_PI_2);
    assert_eq!(p.gravity, 0.0);
}

#[test]
fn every_quantity_has_one_parameter_and_the_committed_bounds() {
    let bounds = committed_bounds();
    let params = real_parameters();
    assert_eq!(params.len(), Quantity::ALL.len());
    for q in Quantity::ALL {
        assert_eq!(params.iter().filter(|(_, p)| *p == q).count(), 1, "{q:?}");
        assert_eq!(variables::of_quantity(q).quantity, Some(q));
    }
    for (v, _) in params {
        let r = v.range.expect("a parameter has a range");
        let finite = |x: f64| x.is_finite().then_some(x);
        assert_eq!(bounds[v.name], (finite(r.min), finite(r.max)), "{}", v.name);
    }
}

/// The model's own check accepts a value exactly where the table's range does; it
/// refuses naming the quantity in its words, not the FMU's.
#[test]
fn the_model_accepts_exactly_the_tables_ranges() {
    let mut refused = 0;
    for (v, q) in real_parameters() {
        let r = v.range.unwrap();
        for value in probes(r.min, r.max) {
            let mut p = Parameters::default();
            q.set(&mut p, value);
            assert_eq!(q.get(&p).to_bits(), value.to_bits());
            let in_table = value.is_finite() && r.contains(value);
            match p.validate() {
                Ok(()) => assert!(in_table, "{} = {value} accepted", v.name),
                // In range alone, refused in combination (5e-324 kg, say): another test's.
                Err(e) if in_table => assert_ne!(e.violation, Violation::Range, "{e}"),
                Err(e) => {
                    assert_eq!((e.quantity, e.violation), (q, Violation::Range));
                    assert!(e.value.to_bits() == value.to_bits() || value.is_nan());
                    let text = e.to_string();
                    assert!(text.starts_with(q.requirement()), "{text}");
                    assert!(!text.contains(&format!("{} =", v.name)), "{text}");
                    match ContactModel::new(p, [0.0, 1.0], [0.0, 0.0]) {
                        Err(ModelError::Parameter(m)) => assert_eq!(m.to_string(), text),
                        other => panic!("{} = {value}: {other:?}", v.name),
                    }
                    refused += 1;
                }
            }
        }
    }
    assert!(refused > 40, "{refused}");
}

/// The FMU's check refuses with the variable's name, the value and the table's range.
#[test]
fn the_fmu_names_the_variable_and_the_tables_range() {
    for (v, q) in real_parameters() {
        let r = v.range.unwrap();
        for value in probes(r.min, r.max) {
            let mut d = InstanceData::default();
            q.set(&mut d.params, value);
            if value.is_finite() && r.contains(value) {
                continue; // accepted, or refused in combination: the tests above and below
            }
            let problem = if value.is_finite() {
                "is out of range"
            } else {
                "is not finite"
            };
            assert_eq!(
                check_parameters(&d).unwrap_err().to_string(),
                format!(
                    "parameter {} = {} {problem}: allowed {}",
                    v.name,
                    value_text(value),
                    v.range_text()
                )
            );
            // The range in the variable's unit; none for a dimensionless one.
            match v.unit {
                Some("1") | None => assert_eq!(v.range_text(), r.text()),
                Some(unit) => assert_eq!(v.range_text(), format!("{} {unit}", r.text())),
            }
        }
    }
}

/// The combinations each range allows but the model refuses, in the FMU's words as the
/// Python package and RELIABILITY.md read them.
#[test]
fn refused_combinations_name_the_fmu_variable() {
    let refusal = |edit: fn(&mut Parameters)| {
        let mut d = InstanceData::default();
        edit(&mut d.params);
        check_parameters(&d).unwrap_err().to_string()
    };
    // The ratio refused: both parameters, the ratio's value (also where the quotient
    // overflows or underflows) and its range.
    assert_eq!(
        refusal(|p| p.normal_stiffness = 5.562684646268003e-309),
        "parameters k_t = 1000000 N/m and k_n = 5.562684646268003e-309 N/m: \
         k_t/k_n = 1.798e314 is out of range: allowed [1e-9, 1e9]"
    );
    assert_eq!(
        refusal(|p| p.tangential_stiffness = 1e-4),
        "parameters k_t = 0.0001 N/m and k_n = 1000000 N/m: k_t/k_n = 1e-10 is out of range: \
         allowed [1e-9, 1e9]"
    );
    assert_eq!(
        refusal(|p| {
            p.tangential_stiffness = 1e-300;
            p.normal_stiffness = 1e20;
        }),
        "parameters k_t = 1e-300 N/m and k_n = 1e20 N/m: k_t/k_n = 1.000e-320 is out of range: \
         allowed [1e-9, 1e9]"
    );
    assert_eq!(
        refusal(|p| {
            p.normal_restitution = 0.05;
            p.separation = Separation::Force;
        }),
        "parameter R_en = 0.05 is out of range: allowed (0.135335, 1] with separation = force and \
         normal_damping = restitution (a linear spring-dashpot whose contact ends at zero force \
         restitutes at least exp(-2) while zeta_n < 1); use normal_damping = eq1 or separation = \
         overlap for a smaller R_en"
    );
    assert_eq!(
        refusal(|p| {
            p.mass = 1e300;
            p.normal_stiffness = 1e-20;
            p.tangential_stiffness = 1e-20;
        }),
        "parameters k_n = 1e-20 N/m and m = 1e300 kg: k_n/m = 1.000e-320 is outside the normal \
         floating-point numbers (about 1e-300 < k/m < 1e300)"
    );
    // A tiny mass is named with the stiffness (each in its range), not blamed on k_n.
    assert_eq!(
        refusal(|p| p.mass = 1e-320),
        "parameters k_n = 1000000 N/m and m = 1e-320 kg: k_n/m = 1.000e326 is outside the \
         normal floating-point numbers (about 1e-300 < k/m < 1e300)"
    );
}

#[test]
fn non_finite_start_values_and_steps_are_refused() {
    let p = Parameters::default();
    for (x, v) in [
        ([f64::NAN, 0.0], [0.0, 0.0]),
        ([0.0, 0.0], [0.0, f64::INFINITY]),
    ] {
        assert!(matches!(
            ContactModel::new(p, x, v),
            Err(ModelError::NonFiniteStart { .. })
        ));
    }
    let mut m = ContactModel::new(p, [0.0, 1.0], [0.0, 0.0]).unwrap();
    let before = *m.state();
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(m.advance(h, [0.0, 0.0], &mut |_| {}), Err(StepError::BadStep(x)) if x.to_bits() == h.to_bits())
        );
    }
    assert!(matches!(
        m.advance(1.0, [f64::NAN, 0.0], &mut |_| {}),
        Err(StepError::BadForce(_))
    ));
    assert_eq!(*m.state(), before, "a refused step changes nothing");
}

/// The contact law is one value of the parameters: read, set on others, and kept by the
/// model built from them.
#[test]
fn the_contact_law_reads_and_sets_as_one_value() {
    use point_mass_impact::model::{ContactLaw, ContactModel, Parameters, Separation};
    let rough = Parameters {
        normal_stiffness: 3e6,
        friction_angle: 0.4,
        separation: Separation::Force,
        normal_restitution: 0.6,
        ..Parameters::default()
    };
    let law: ContactLaw = rough.law();
    let base = Parameters {
        mass: 2.0,
        gravity: 9.81,
        ..Parameters::default()
    };
    let on_rough = base.with_law(&law);
    assert_eq!(on_rough.law(), law);
    assert_eq!((on_rough.mass, on_rough.gravity), (2.0, 9.81));
    assert_eq!(rough.with_law(&rough.law()), rough);
    let model = ContactModel::new(on_rough, [0.0, 1.0], [0.0, 0.0]).unwrap();
    assert_eq!(model.law(), law);
}
