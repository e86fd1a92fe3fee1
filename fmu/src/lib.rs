//! `dilateddem-fmu`: placeholder for the FMI 2.0 co-simulation adapter of DilatedDEM.
//!
//! **Status: planned (issue 6); nothing here works yet.** This crate exports no `fmi2*`
//! function and builds no FMU. It exists so that the workspace layout is in place.
//!
//! The plan: a thin adapter on the solver API and nothing else, the
//! [`dilateddem::World`] (one instance per FMU instance, owning its own thread pool) and its
//! exact snapshot ([`dilateddem::World::snapshot`] / [`dilateddem::World::restore`] behind
//! `fmi2GetFMUstate` and `fmi2SerializeFMUstate`). The variables, their units and the
//! capabilities are fixed by `../../shared/spec/interfaces.md` ("FMI 2.0 co-simulation FMU");
//! `modelDescription.xml` will live in `../modelDescription/`. The crate type becomes
//! `cdylib` when the exports exist.
