//! Hostile and careless inputs: what mobman does so that no file, argument or folder it is given
//! can make it run code, touch files it did not write, hang or crash.
//!
//! - [`shell`]: quoting of every word put into a generated script;
//! - [`budget`]: the stated limits of a run, a sweep, a page and a figure, known before any
//!   work starts (docs/cli.md lists them and the flag that lifts each);
//! - [`files`]: input files measured before they are read, and only regular files read;
//! - [`interrupt`]: the flag a signal (Ctrl-C, SIGTERM, SIGHUP) sets, which every long loop
//!   and reader looks at;
//! - [`guard`]: a panic inside a dependency (a mesh reader) caught at the boundary and turned
//!   into a typed error, without printing a panic message.

pub mod budget;
pub mod files;
pub mod guard;
pub mod interrupt;
pub mod shell;
