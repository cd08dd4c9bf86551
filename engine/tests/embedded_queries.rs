//! The embedded policy queries against rules/queries/ of the checkout.

#[test]
fn the_checkouts_queries_are_the_embedded_ones_and_every_file_is_embedded() {
    assert_eq!(
        geosem_engine::QuerySet::embedded_changed(),
        Vec::<String>::new()
    );
}
