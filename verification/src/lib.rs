//! Verification harness of the `fdem` solver: shared helpers of the
//! verification tests (reference comparisons, property and snapshot tests).
