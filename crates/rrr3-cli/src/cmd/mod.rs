//! One module per command, each with its arguments and its `cmd_*` function (as cargo and
//! ripgrep are laid out); what they share is in `crate::common`.

pub(crate) mod animate;
pub(crate) mod atlas;
pub(crate) mod corridor;
pub(crate) mod design;
pub(crate) mod fk;
pub(crate) mod ik;
pub(crate) mod init;
pub(crate) mod run;
pub(crate) mod sweep;
