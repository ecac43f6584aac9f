//! Analyses other than time stepping: natural frequencies and mode shapes
//! ([`modal`]), the linear static solution ([`linear_static`]) and static
//! frictionless contact ([`static_contact`]).

pub mod linear_static;
pub mod modal;
pub mod static_contact;
