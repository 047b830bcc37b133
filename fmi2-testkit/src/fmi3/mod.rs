//! The FMI 3.0 interface of the same binaries: [`loader`] resolves the 75
//! `fmi3*` symbols, [`conformance`] checks them against the FMI 3.0
//! standard and the FMUs' FMI 3.0 contract, [`fuzz`] drives them with
//! random call sequences. Checks that are the same for both interfaces
//! are written once over [`crate::driver::Driver`].

pub mod conformance;
pub mod fuzz;
pub mod loader;

use fmi2::variables::{VarType, FMI3_TIME_VALUE_REFERENCE};
use fmi2::{Model, Status};
use loader::Instance3;
use std::path::PathBuf;

/// The checked-in FMI 3.0 description of `M`
/// (`modelDescription/fmi3/<modelIdentifier>.xml`).
pub fn description_path<M: Model>() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../modelDescription/fmi3")
        .join(format!("{}.xml", M::MODEL_IDENTIFIER))
}

/// The `instantiationToken` of the checked-in FMI 3.0 description of `M`,
/// read at run time as an importer reads it from the archive (panics with
/// the path if the file or the attribute is missing).
pub fn instantiation_token<M: Model>() -> String {
    let path = description_path::<M>();
    let xml = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}: the checked-in FMI 3.0 description of {} is missing",
            path.display(),
            M::MODEL_IDENTIFIER
        )
    });
    fmi2::build_support::instantiation_token_attribute(&xml)
        .unwrap_or_else(|| panic!("{}: no instantiationToken attribute", path.display()))
        .to_string()
}

/// The FMI 3.0 type of a variable of the table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type3 {
    Float64,
    Int32,
    /// An enumeration: accessed with fmi3GetInt64/fmi3SetInt64.
    Int64,
    Boolean,
}

/// One FMI 3.0 variable of `M`: reference, type, number of elements.
#[derive(Clone, Copy, Debug)]
pub struct Var3 {
    pub vr: u32,
    pub ty: Type3,
    pub len: usize,
    /// Index of its (first) row in `M::VARIABLES`.
    pub row: usize,
}

/// The FMI 3.0 view of `M`'s table: every row except array elements after
/// the first; an array's first row stands for all `len` elements.
pub fn variables3<M: Model>() -> Vec<Var3> {
    M::VARIABLES
        .iter()
        .enumerate()
        .filter_map(|(row, v)| {
            let vr = v.value_reference;
            let mut len = 1;
            for a in M::ARRAYS {
                let first = a.first_value_reference;
                if vr > first && vr < first + a.len as u32 {
                    return None;
                }
                if vr == first {
                    len = a.len;
                }
            }
            let ty = match v.var_type() {
                VarType::Real => Type3::Float64,
                VarType::Integer if v.enumeration.is_some() => Type3::Int64,
                VarType::Integer => Type3::Int32,
                VarType::Boolean => Type3::Boolean,
            };
            Some(Var3 { vr, ty, len, row })
        })
        .collect()
}

/// Every value of every FMI 3.0 variable of `M` as bits, read with one call
/// per type, and last the FMU time (the independent variable `time`;
/// `None` if a getter refused): what "a refused call changes nothing"
/// compares.
pub fn snapshot<M: Model>(s: &Instance3) -> Option<Vec<u64>> {
    let vars = variables3::<M>();
    let of = |ty: Type3| -> (Vec<u32>, usize) {
        let v: Vec<&Var3> = vars.iter().filter(|v| v.ty == ty).collect();
        (
            v.iter().map(|v| v.vr).collect(),
            v.iter().map(|v| v.len).sum(),
        )
    };
    let mut bits = Vec::new();
    let (vrs, n) = of(Type3::Float64);
    let (status, values) = s.get_float64(&vrs, n);
    (status == Status::Ok).then_some(())?;
    bits.extend(values.iter().map(|x| x.to_bits()));
    let (vrs, n) = of(Type3::Int32);
    let (status, values) = s.get_int32(&vrs, n);
    (status == Status::Ok).then_some(())?;
    bits.extend(values.iter().map(|&x| x as u32 as u64));
    let (vrs, n) = of(Type3::Int64);
    let (status, values) = s.get_int64(&vrs, n);
    (status == Status::Ok).then_some(())?;
    bits.extend(values.iter().map(|&x| x as u64));
    let (vrs, n) = of(Type3::Boolean);
    let (status, values) = s.get_boolean(&vrs, n);
    (status == Status::Ok).then_some(())?;
    bits.extend(values.iter().map(|&x| x as u64));
    let (status, time) = s.get_float64(&[FMI3_TIME_VALUE_REFERENCE], 1);
    (status == Status::Ok).then_some(())?;
    bits.push(time[0].to_bits());
    Some(bits)
}
