//! What goes in and out of a run: input size limits ([`limits`]), the history in
//! memory and on disk with the summary ([`history`], [`output`]), the run folder
//! ([`run_folder`]), VTK files ([`vtk`], `run_vtk`) and SVG charts ([`chart`],
//! [`shape_chart`], and a run's charts), the last three behind the `plots` feature.

#[cfg(feature = "plots")]
pub mod chart;
pub mod history;
pub mod limits;
pub mod output;
#[cfg(feature = "plots")]
pub(crate) mod run_charts;
pub mod run_folder;
pub(crate) mod run_vtk;
#[cfg(feature = "plots")]
pub mod shape_chart;
pub mod vtk;
