//! Neighbour search: a uniform-grid cell list (counting sort by cell) producing a CSR
//! neighbour graph, with periodic images along any axis.

mod brute_force;
mod cell_list;
mod graph;

pub use brute_force::brute_force_graph;
pub use cell_list::NeighbourSearch;
pub use graph::NeighbourGraph;
