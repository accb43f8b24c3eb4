//! File formats: Chrono Workbench files, VTU/PVD for ParaView, CSV.
pub mod svg;
