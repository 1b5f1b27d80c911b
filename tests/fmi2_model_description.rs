//! The committed modelDescription/<Name>.xml files equal what the code generates (so the GUID
//! the binaries check is the one in the committed XML); the XML reads back with fmi-schema; the
//! variable-table rules reject bad tables.
//!
//! To regenerate after changing a variable table:
//! `cargo run -p fmu-build -- --write-model-descriptions`, or run this test with
//! `CONTACTLINE_WRITE_MODEL_DESCRIPTIONS=1`.

use std::str::FromStr;

use contactline::fmi2::{Causality, Table, Type, Unit, Variable};
use fmi_schema::fmi2::Fmi2ModelDescription;

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn committed_model_descriptions_are_current() {
    let write = std::env::var_os("CONTACTLINE_WRITE_MODEL_DESCRIPTIONS").is_some();
    let mut stale = Vec::new();
    for f in contactline::fmu::all() {
        let path = root().join("modelDescription").join(format!("{}.xml", f.model_name));
        let generated = (f.model_description)();
        if write {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, &generated).unwrap();
            continue;
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        if committed != generated {
            stale.push(path.display().to_string());
        }
    }
    assert!(
        stale.is_empty(),
        "{stale:?} differ from the generator: run `cargo run -p fmu-build -- --write-model-descriptions` and commit"
    );
}

#[test]
fn guid_is_pinned_to_the_committed_xml() {
    use contactline::fmi2::guid;
    use contactline::fmu::{catenary::Catenary, pantograph::Pantograph, train_body::TrainBody};
    for (name, g) in [
        ("Pantograph", guid::<Pantograph>()),
        ("Catenary", guid::<Catenary>()),
        ("TrainBody", guid::<TrainBody>()),
        ("Oscillator", guid::<contactline::fmi2::test_model::Oscillator>()),
    ] {
        let xml = std::fs::read_to_string(root().join(format!("modelDescription/{name}.xml"))).unwrap();
        let md = Fmi2ModelDescription::from_str(&xml).unwrap();
        assert_eq!(md.guid, g, "{name}");
    }
}

#[test]
fn generated_xml_reads_back_with_fmi_schema() {
    for f in contactline::fmu::all() {
        let xml = (f.model_description)();
        let md = Fmi2ModelDescription::from_str(&xml).unwrap_or_else(|e| panic!("{}: {e}", f.model_name));
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.model_name, f.model_name);
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, f.model_identifier);
        assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
        assert_eq!(cs.can_serialize_fmu_state, Some(true));
        assert_eq!(cs.can_interpolate_inputs, Some(false));
        assert_eq!(cs.provides_directional_derivative, Some(false));
        let n_out = md
            .model_variables
            .variables
            .iter()
            .filter(|v| v.causality == fmi_schema::fmi2::Causality::Output)
            .count();
        assert_eq!(md.model_structure.outputs.unknowns.len(), n_out);
        // Outputs are listed by 1-based index in ascending order and have no direct feedthrough.
        let idx: Vec<u32> = md.model_structure.outputs.unknowns.iter().map(|u| u.index).collect();
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
        assert!(xml.contains("dependencies=\"\""));
        for u in &md.model_structure.outputs.unknowns {
            let v = &md.model_variables.variables[u.index as usize - 1];
            assert_eq!(v.causality, fmi_schema::fmi2::Causality::Output);
        }
        let units = md.unit_definitions.as_ref().unwrap();
        assert!(units.units.iter().all(|u| u.base_unit.is_some()));
    }
}

#[test]
fn planned_interfaces_are_present() {
    use contactline::fmi2::Fmi2Model;
    use contactline::fmu::{catenary::Catenary, pantograph::Pantograph};
    let p = Table::new(Pantograph::variables()).unwrap();
    let names = |t: &Table, c: Causality| t.variables.iter().filter(|v| v.causality == c).map(|v| v.name.clone()).collect::<Vec<_>>();
    assert_eq!(
        names(&p, Causality::Parameter),
        ["preset", "working_height_m", "uplift_n", "aerodynamic_uplift", "uplift_static_n", "uplift_aero_n_per_kmh2", "contact_stiffness_n_per_m"]
    );
    assert_eq!(
        names(&p, Causality::Input),
        ["strip1_contact_force_n", "strip2_contact_force_n", "roof_displacement_m", "roof_velocity_m_per_s", "speed_kmh"]
    );
    assert_eq!(
        names(&p, Causality::Output),
        ["strip1_height_m", "strip2_height_m", "strip1_velocity_m_per_s", "strip2_velocity_m_per_s", "strip_count", "roof_force_n"]
    );
    let c = Table::new(Catenary::variables()).unwrap();
    assert_eq!(
        names(&c, Causality::Parameter),
        [
            "catenary_file", "contact_stiffness_n_per_m", "start_position_m", "strip_offset_m", "use_position_input", "pantograph_uplift_n",
            "contact_wire_height_m", "pantograph_count", "pantograph2_offset_m", "pantograph3_offset_m", "pantograph4_offset_m"
        ]
    );
    let inputs = names(&c, Causality::Input);
    assert_eq!(inputs[..4], ["speed_kmh", "pantograph_position_m", "strip1_height_m", "strip2_height_m"]);
    assert_eq!(inputs.len(), 4 + 3 * 2);
    let outputs = names(&c, Causality::Output);
    assert_eq!(
        outputs[..6],
        ["strip1_contact_force_n", "strip2_contact_force_n", "wire1_height_m", "wire2_height_m", "position_m", "max_support_uplift_m"]
    );
    assert_eq!(outputs.len(), 6 + 3 * 5);
    assert_eq!(c.get(100).unwrap().unit, Some(Unit::KmPerH));
    // Pantograph 2 at the value references reserved for it: inputs 110–111, outputs 210–214.
    let name = |vr: u32| c.get(vr).unwrap().name.clone();
    assert_eq!(
        [110, 111, 210, 211, 212, 213, 214].map(name),
        [
            "pantograph2_strip1_height_m", "pantograph2_strip2_height_m", "pantograph2_strip1_contact_force_n", "pantograph2_strip2_contact_force_n",
            "pantograph2_wire1_height_m", "pantograph2_wire2_height_m", "pantograph2_position_m"
        ]
        .map(String::from)
    );
    let t = Table::new(contactline::fmu::train_body::TrainBody::variables()).unwrap();
    let inputs = names(&t, Causality::Input);
    assert_eq!(inputs, ["speed_kmh", "roof1_force_n", "roof2_force_n", "roof3_force_n", "roof4_force_n"]);
    let outputs = names(&t, Causality::Output);
    assert!(outputs.starts_with(&["roof1_displacement_m".to_string(), "roof1_velocity_m_per_s".to_string()]), "{outputs:?}");
}

#[test]
fn units_have_si_base_exponents() {
    let kmh = Unit::KmPerH.base();
    assert_eq!((kmh.m, kmh.s, kmh.factor), (1, -1, 1.0 / 3.6));
    let n = Unit::N.base();
    assert_eq!((n.kg, n.m, n.s), (1, 1, -2));
    let nm = Unit::NM.base();
    assert_eq!((nm.kg, nm.m, nm.s), (1, 2, -2));
    assert_eq!(Unit::NPerM.base().s, -2);
    let xml = contactline::fmi2::model_description_xml::<contactline::fmu::catenary::Catenary>();
    assert!(xml.contains("<Unit name=\"km/h\">\n      <BaseUnit m=\"1\" s=\"-1\" factor=\"0.2777777777777778\"/>"), "{xml}");
}

#[test]
fn bad_tables_are_rejected() {
    let ok = || Variable::input(1, "u", 0.0, "");
    assert!(Table::new(vec![ok(), Variable::input(1, "v", 0.0, "")]).unwrap_err().contains("duplicate value reference"));
    assert!(Table::new(vec![ok(), Variable::input(2, "u", 0.0, "")]).unwrap_err().contains("duplicate name"));
    assert!(Table::new(vec![Variable::output(1, "y", Type::Integer, "").unit(Unit::M)]).unwrap_err().contains("unit"));
    let mut v = Variable::output(1, "y", Type::String, "");
    v.variability = contactline::fmi2::Variability::Continuous;
    assert!(Table::new(vec![v]).unwrap_err().contains("only Real"));
    let mut v = ok();
    v.initial = Some(contactline::fmi2::Initial::Exact);
    assert!(Table::new(vec![v]).unwrap_err().contains("initial"));
    assert!(Table::new(vec![Variable::parameter(1, "p", f64::NAN, "")]).unwrap_err().contains("not finite"));
    assert!(Table::new(vec![Variable::parameter(1, "p", -1.0, "").min(0.0)]).unwrap_err().contains("outside"));
    let mut v = Variable::parameter(1, "p", 1.0, "");
    v.variability = contactline::fmi2::Variability::Continuous;
    assert!(Table::new(vec![v]).is_err());
}
