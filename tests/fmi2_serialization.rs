//! FMU state (FMI 2.0 §2.1.8): rollback, serialization across instances, refusal of wrong,
//! truncated and corrupted blobs; independence and determinism of instances.

mod common;
use common::*;
use contactline::fmu::oscillator::Oscillator;

contactline::export_fmi2!(Oscillator);
use fmi2_exports::*;

struct Osc {
    c: fmi2Component,
    name: String,
}

impl Osc {
    fn new(name: &str) -> Osc {
        let cb = callbacks();
        let c = unsafe {
            fmi2Instantiate(cs(name).as_ptr(), fmi2Type_fmi2CoSimulation, cs(&guid()).as_ptr(), std::ptr::null(), &cb, 0, 0)
        };
        assert!(!c.is_null());
        Osc { c, name: name.into() }
    }
    fn init(&self) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            assert_eq!(fmi2ExitInitializationMode(self.c), OK);
        }
    }
    fn time(&self) -> f64 {
        let mut t = 0.0;
        assert_eq!(unsafe { fmi2GetRealStatus(self.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) }, OK);
        t
    }
    /// Steps n times by h with a force ramp, returns (x, v) bits.
    fn run(&self, n: usize, h: f64) -> (u64, u64) {
        for _ in 0..n {
            let t = self.time();
            let f = (3.0 * t).sin();
            assert_eq!(unsafe { fmi2SetReal(self.c, &vr::FORCE_N, 1, &f) }, OK);
            assert_eq!(unsafe { fmi2DoStep(self.c, t, h, 0) }, OK, "{:?}", errors(&self.name));
        }
        self.outputs()
    }
    fn outputs(&self) -> (u64, u64) {
        let vrs = [vr::POSITION_M, vr::VELOCITY_M_PER_S];
        let mut out = [0.0; 2];
        assert_eq!(unsafe { fmi2GetReal(self.c, vrs.as_ptr(), 2, out.as_mut_ptr()) }, OK);
        (out[0].to_bits(), out[1].to_bits())
    }
    fn get_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(unsafe { fmi2GetFMUstate(self.c, &mut s) }, OK);
        assert!(!s.is_null());
        s
    }
    fn serialize(&self, s: fmi2FMUstate) -> Vec<u8> {
        let mut n = 0usize;
        assert_eq!(unsafe { fmi2SerializedFMUstateSize(self.c, s, &mut n) }, OK);
        let mut buf = vec![0u8; n];
        assert_eq!(unsafe { fmi2SerializeFMUstate(self.c, s, buf.as_mut_ptr() as *mut fmi2Byte, n) }, OK);
        buf
    }
    fn deserialize(&self, blob: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        let st = unsafe { fmi2DeSerializeFMUstate(self.c, blob.as_ptr() as *const fmi2Byte, blob.len(), &mut s) };
        (st, s)
    }
}
impl Drop for Osc {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) }
    }
}

#[test]
fn rollback_gives_the_same_bits() {
    let o = Osc::new("rollback");
    o.init();
    o.run(10, 1e-3);
    let s = o.get_state();
    let t_saved = o.time();
    let a = o.run(50, 1e-3);
    assert_eq!(unsafe { fmi2SetFMUstate(o.c, s) }, OK);
    assert_eq!(o.time(), t_saved, "time restored");
    let b = o.run(50, 1e-3);
    assert_eq!(a, b);
    // Overwrite the same state in place, then free it.
    let mut s2 = s;
    assert_eq!(unsafe { fmi2GetFMUstate(o.c, &mut s2) }, OK);
    assert_eq!(s2, s);
    assert_eq!(unsafe { fmi2FreeFMUstate(o.c, &mut s2) }, OK);
    assert!(s2.is_null());
    assert_eq!(unsafe { fmi2SetFMUstate(o.c, s) }, ERROR, "freed state is refused");
    assert!(last_error("rollback").contains("not a state of this instance"));
}

#[test]
fn serialized_state_restores_bit_exactly_in_a_fresh_instance() {
    let a = Osc::new("ser-a");
    a.init();
    a.run(20, 1e-3);
    let blob = a.serialize(a.get_state());
    let ra = a.run(30, 1e-3);

    let b = Osc::new("ser-b");
    let (st, s) = b.deserialize(&blob);
    assert_eq!(st, OK, "{:?}", errors("ser-b"));
    assert_eq!(unsafe { fmi2SetFMUstate(b.c, s) }, OK);
    let rb = b.run(30, 1e-3);
    assert_eq!(ra, rb);
    // Re-serializing the deserialized state gives the same bytes.
    assert_eq!(b.serialize(s), blob);
}

#[test]
fn wrong_truncated_or_corrupted_blobs_are_refused() {
    let o = Osc::new("corrupt");
    o.init();
    o.run(3, 1e-3);
    let blob = o.serialize(o.get_state());
    for i in 0..blob.len() {
        let mut bad = blob.clone();
        bad[i] ^= 0x5a;
        assert_eq!(o.deserialize(&bad).0, ERROR, "flipped byte {i} accepted");
    }
    for n in 0..blob.len() {
        assert_eq!(o.deserialize(&blob[..n]).0, ERROR, "truncated to {n} accepted");
    }
    let mut longer = blob.clone();
    longer.push(0);
    assert_eq!(o.deserialize(&longer).0, ERROR);
    assert_eq!(o.deserialize(b"not a state at all, but long enough to have a header").0, ERROR);
    assert!(last_error("corrupt").contains("wrong magic"), "{}", last_error("corrupt"));
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2DeSerializeFMUstate(o.c, std::ptr::null(), 10, &mut s) }, ERROR);
    // The instance still works.
    let (st, s) = o.deserialize(&blob);
    assert_eq!(st, OK);
    assert_eq!(unsafe { fmi2SetFMUstate(o.c, s) }, OK);
}

#[test]
fn blob_of_another_fmu_is_refused() {
    use contactline::fmi2::state;
    use contactline::fmi2::Table;
    let table = Table::new(<Oscillator as contactline::fmi2::Fmi2Model>::variables()).unwrap();
    let o = Osc::new("other-guid");
    o.init();
    let blob = o.serialize(o.get_state());
    let err = state::deserialize(&blob, "{another-guid}", &table).unwrap_err();
    assert!(err.contains("another GUID"), "{err}");
    let ok = state::deserialize(&blob, &guid(), &table).unwrap();
    assert_eq!(state::serialize(&ok, &guid()), blob);
}

#[test]
fn states_from_another_instance_are_refused_by_handle() {
    let a = Osc::new("handle-a");
    let b = Osc::new("handle-b");
    let s = a.get_state();
    assert_eq!(unsafe { fmi2SetFMUstate(b.c, s) }, ERROR);
    let mut s2 = s;
    assert_eq!(unsafe { fmi2GetFMUstate(b.c, &mut s2) }, ERROR);
}

#[test]
fn state_can_be_taken_before_initialization() {
    let o = Osc::new("early");
    let s = o.get_state();
    o.init();
    o.run(5, 1e-3);
    assert_eq!(unsafe { fmi2SetFMUstate(o.c, s) }, OK);
    // Back in state Instantiated: a step is refused, initialization works again.
    assert_eq!(unsafe { fmi2DoStep(o.c, 0.0, 1e-3, 0) }, ERROR);
    o.init();
    o.run(5, 1e-3);
}

#[test]
fn instances_are_independent_and_deterministic() {
    let a = Osc::new("ind-a");
    let b = Osc::new("ind-b");
    let x0 = 0.2;
    assert_eq!(unsafe { fmi2SetReal(b.c, &vr::X0_M, 1, &x0) }, OK);
    a.init();
    b.init();
    let ra = a.run(40, 1e-3);
    let rb = b.run(40, 1e-3);
    assert_ne!(ra, rb);
    let c = Osc::new("ind-c");
    c.init();
    assert_eq!(c.run(40, 1e-3), ra, "same inputs, same bits");
    // Interleaved stepping from threads gives the same bits too.
    let d = Osc::new("ind-d");
    d.init();
    let dc = d.c as usize;
    let h = std::thread::spawn(move || {
        let d = Osc { c: dc as fmi2Component, name: "ind-d".into() };
        let r = d.run(40, 1e-3);
        std::mem::forget(d);
        r
    });
    assert_eq!(h.join().unwrap(), ra);
}
