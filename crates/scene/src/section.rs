//! `section!`: a flat scene section (`[physics]`, `[robot]`, `[cubes.NAME]`, ...) declared once.
//!
//! Each field is written once, with its doc, type, default and (if not plain optional) how it
//! is read:
//!
//! ```text
//! section! {
//!     /// `[robot]`: the arm and where it stands.
//!     pub struct Robot {
//!         /// The arm's URDF; required. ...
//!         pub urdf: PathBuf = PathBuf::new() => required,
//!         /// Joint position-motor stiffness; default 1e4 N·m/rad. ...
//!         pub joint_stiffness_nm_rad: f64 = Self::DEFAULT_JOINT_STIFFNESS_NM_RAD,
//!         /// Joint position-motor damping; default from the stiffness. ...
//!         pub joint_damping_nms_rad: f64 = Self::default_damping_nms_rad(joint_stiffness_nm_rad),
//!     }
//!     /// The optional fields at their defaults; ...
//!     impl Default;
//! }
//! ```
//!
//! and the macro writes:
//!
//! - the struct, with the docs given and `#[derive(Debug, Clone, PartialEq, Serialize)]`; its
//!   field order is the order the fields are written in the TOML output;
//! - `impl Default`: each default is evaluated in field order into a local named as the field,
//!   so a default may name an earlier field (`joint_damping_nms_rad` above);
//! - `pub(crate) fn read(f: Fields, <context>, out: &mut Vec<Problem>) -> Self`: reads each
//!   field from the key of the same name, reports what is wrong (a type error, a missing
//!   required key) into `out`, falls back to the default, and ends with `Fields::finish`, which
//!   reports the keys nobody asked for. The defaults are evaluated as in `Default` but after
//!   the reads, so a default that names an earlier field sees the value actually read (the
//!   damping follows an overridden stiffness).
//!
//! `=> how` or `=> how(args, ...)` after a default reads the key with the `Fields` method
//! `how(key, args, ..., out) -> Option<T>` instead of `Fields::opt`: `required` (reports
//! `missing key`; the default is then only the placeholder that the semantic checks skip, the
//! section being marked broken) or `ranged(min, max)` (an integer in `min..=max`). `None` from
//! any of them means "use the default", the problem (if any) having been pushed.
//!
//! The optional clauses after the struct, in this order:
//!
//! - `impl Default;` carries the docs of `Default::default` (a section that needs none may
//!   leave it out).
//! - `context(name: Type = value, ...);` gives the defaults more to go on than the earlier
//!   fields: each is an argument of `read` and a local that `Default` sets to `value`. A
//!   cube's colour defaults by the cube's name, which is the key of its table
//!   (`[cubes.red]`), not one of its fields. (Why not hand `read` a `defaults: Self` to fall
//!   back on instead: a default is an expression over what was read, as the damping's is, so
//!   a precomputed value would be wrong there; with a context there is one way to default.)
//! - `read_order(field, ...);` reads the keys in this order instead of field order. The order
//!   keys are read in is visible: problems are reported in it and an unknown key's
//!   "expected one of" lists the keys in it. It must name every field exactly once, which the
//!   compiler checks (see `@read_all`).

/// Declares a scene section: see the module doc.
macro_rules! section {
    // How one field is read: `Fields::opt` unless the field names a method.
    (@read $f:ident $out:ident $key:ident) => {
        $f.opt(stringify!($key), $out)
    };
    (@read $f:ident $out:ident $key:ident $how:ident $(( $($arg:expr),* ))?) => {
        $f.$how(stringify!($key), $($($arg,)*)? $out)
    };

    // The reads, in `read_order` if one was given, else in field order. Each
    // `let x = x(..)` shadows the reader `x` with its `Option`, so a field left out of
    // `read_order` stays a closure and one named twice calls an `Option`: both fail to compile
    // when the defaults `match` on it.
    (@read_all $f:ident $out:ident [] [$($field:ident)*]) => {
        $( let $field = $field(&mut $f, $out); )*
    };
    (@read_all $f:ident $out:ident [$($order:ident)+] [$($field:ident)*]) => {
        $( let $order = $order(&mut $f, $out); )*
    };

    (
        $(#[$attr:meta])*
        $vis:vis struct $name:ident {
            $(
                $(#[$field_attr:meta])*
                $field_vis:vis $field:ident : $ty:ty = $default:expr
                    $(=> $how:ident $(( $($arg:expr),* $(,)? ))? )?
            ),* $(,)?
        }
        $( $(#[$default_attr:meta])* impl Default; )?
        $( context( $($context:ident : $context_ty:ty = $context_default:expr),* $(,)? ); )?
        $( read_order( $($order:ident),* $(,)? ); )?
    ) => {
        $(#[$attr])*
        #[derive(Debug, Clone, PartialEq, ::serde::Serialize)]
        $vis struct $name {
            $(
                $(#[$field_attr])*
                $field_vis $field: $ty,
            )*
        }

        impl Default for $name {
            $($(#[$default_attr])*)?
            fn default() -> Self {
                $($( let $context: $context_ty = $context_default; )*)?
                $( let $field: $ty = $default; )*
                Self { $($field),* }
            }
        }

        impl $name {
            /// Reads the section from `f`, pushing every problem into `out`; a field that is
            /// absent or wrong gets its default.
            pub(crate) fn read(
                mut f: $crate::read::Fields<'_>,
                $($( $context: $context_ty, )*)?
                out: &mut Vec<$crate::Problem>,
            ) -> Self {
                // A reader per field, named as the field ...
                $(
                    let $field = |f: &mut $crate::read::Fields<'_>,
                                  out: &mut Vec<$crate::Problem>|
                     -> Option<$ty> {
                        section!(@read f out $field $($how $(( $($arg),* ))?)?)
                    };
                )*
                // ... called in read order, each replacing itself with what it read ...
                section!(@read_all f out [$($($order)*)?] [$($field)*]);
                // ... and the defaults, in field order, for what was absent or wrong.
                $(
                    let $field: $ty = match $field {
                        Some(value) => value,
                        None => $default,
                    };
                )*
                f.finish(out);
                Self { $($field),* }
            }
        }
    };
}
