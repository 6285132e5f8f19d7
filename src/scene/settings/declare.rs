//! The one declaration a setting has. [`settings_group!`] turns a list of
//! settings into the defaulted settings struct (whose field names are the
//! scene file's TOML keys, read by serde), its command-line flags (a
//! `clap::Args` group with an `Option` per setting: `Some` where the flag was
//! given) and the `apply` that puts the given flags onto the settings, so
//! that adding a setting is one entry and a field cannot lose its key or its
//! flag by being forgotten in one of three places.

/// One settings group, each entry:
///
/// ```text
/// /// rustdoc of the field
/// field: Type = default,
///     flag FlagType [=> conversion], [clap arg attributes];
/// ```
///
/// The flag's value is converted into the field's with `conversion` (a
/// function or closure; identity when left out). `[skip]` as the attributes
/// declares a scene-file-only setting (the test in `tests/settings_decl.rs`
/// lists those allowed). The arg's id is the field's name, which the test
/// relies on to find each field's flag; its help is `help = "..."`, not a
/// doc comment (clap would take the doc comment for the help).
macro_rules! settings_group {
    (
        $(#[$meta:meta])*
        pub struct $name:ident, flags $flags:ident {
            $(
                $(#[doc = $doc:literal])*
                $field:ident: $ty:ty = $default:expr,
                    flag $fty:ty $(=> $conv:expr)?, [$($arg:tt)*];
            )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct $name {
            $( $(#[doc = $doc])* pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                $name { $( $field: $default, )* }
            }
        }

        #[doc = concat!("The command-line flags of [`", stringify!($name),
            "`]: each one given (`Some`) overrides its setting.")]
        #[derive(Debug, Clone, Default, clap::Args)]
        pub struct $flags {
            $(
                #[arg($($arg)*)]
                pub $field: Option<$fty>,
            )*
        }

        impl $flags {
            /// The flags given onto `s` (the scene file's or the defaults).
            pub fn apply(&self, s: &mut $name) {
                $(
                    if let Some(v) = &self.$field {
                        let v = v.clone();
                        $( let v = ($conv)(v); )?
                        s.$field = v;
                    }
                )*
            }
        }
    };
}

/// `clap::ValueEnum` for a settings enum: its values on the command line are
/// its serde (TOML) names, written once here, without per-value help (as
/// the flags have always shown them).
macro_rules! value_enum {
    ($name:ident { $($variant:ident = $value:literal),* $(,)? }) => {
        impl clap::ValueEnum for $name {
            fn value_variants<'a>() -> &'a [Self] {
                &[$($name::$variant),*]
            }
            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                Some(clap::builder::PossibleValue::new(match self {
                    $($name::$variant => $value),*
                }))
            }
        }
    };
}

pub(crate) use {settings_group, value_enum};
