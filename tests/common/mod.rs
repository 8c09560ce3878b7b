//! The shared harness of the integration tests.
//!
//! Every physics check holds in 2D and in 3D: `in_both_dims! { ... }` compiles the items it
//! is given twice, in a module `dim2` where `talus` is `talus2d` and in a module `dim3` where
//! it is `talus3d`, each with the helpers of `harness.rs`.

#[macro_export]
macro_rules! in_both_dims {
    ($($item:item)*) => {
        mod dim2 {
            #[allow(unused_imports)]
            use talus2d as talus;
            include!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/common/harness.rs"));
            $($item)*
        }
        mod dim3 {
            #[allow(unused_imports)]
            use talus3d as talus;
            include!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/common/harness.rs"));
            $($item)*
        }
    };
}
