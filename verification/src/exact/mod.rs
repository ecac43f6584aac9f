pub mod bar_impact;
pub mod wedge;
pub mod rigid;
