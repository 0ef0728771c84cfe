//! `nimbus measure`: the molaR measures on shapes with known answers, molaR's published values
//! on its example tooth, and the command line.

mod cli;
mod data;
mod shapes;
