pub mod bar_impact;
pub mod rigid;
pub mod wedge;
