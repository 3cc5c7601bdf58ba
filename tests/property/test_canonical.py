"""The canonical form up to similarity: invariant under every similarity and
relabelling, and shared only by similar configurations."""
from fractions import Fraction

from hypothesis import given, settings
from hypothesis import strategies as st

from gatherlab.geometry.canonical import canonical, canonical_form
from gatherlab.geometry.similarity import apply, find_similarity
from tests.strategies import configurations

# rational rotations from Pythagorean triples, rational scales, any translation and reflection
_TRIPLES = [(1, 0, 1), (0, 1, 1), (3, 4, 5), (5, 12, 13), (8, 15, 17), (20, 21, 29)]
similarities = st.builds(
    lambda t, sx, sy, s, reflect, wx, wy: ((Fraction(sx * t[0], t[2]) * s, Fraction(sy * t[1], t[2]) * s),
                                         reflect, (wx, wy)),
    st.sampled_from(_TRIPLES), st.sampled_from([1, -1]), st.sampled_from([1, -1]),
    st.fractions(min_value=Fraction(1, 8), max_value=8, max_denominator=16).filter(lambda s: s > 0),
    st.booleans(), st.fractions(-5, 5, max_denominator=7), st.fractions(-5, 5, max_denominator=7))


@settings(max_examples=300, deadline=None)
@given(configurations(max_size=8), similarities, st.randoms(use_true_random=False))
def test_a_similar_relabelled_configuration_has_the_same_form(config, sim, rng):
    image = [apply(sim, p) for p in config]
    rng.shuffle(image)
    assert canonical_form(image) == canonical_form(config)


@settings(max_examples=300, deadline=None)
@given(configurations(max_size=6), configurations(max_size=6))
def test_the_same_form_only_for_similar_configurations(a, b):
    same_form = canonical_form(a) == canonical_form(b)
    gathered = len(set(a)) == 1 or len(set(b)) == 1
    if gathered:
        assert same_form == (len(set(a)) == len(set(b)) == 1 and len(a) == len(b))
    else:
        assert same_form == (len(a) == len(b) and find_similarity(a, b) is not None)


@settings(max_examples=200, deadline=None)
@given(configurations(min_size=2, max_size=8))
def test_the_similarity_maps_the_configuration_onto_its_form(config):
    form, sim = canonical(config)
    if sim is None:
        assert form == ("gathered", len(config)) and len(set(config)) == 1
        return
    images = sorted((*apply(sim, p), 1) for p in config)
    merged: dict = {}
    for x, y, k in images:
        merged[(x, y)] = merged.get((x, y), 0) + k
    den, numerators = form  # the normalised points over their least common denominator
    points = tuple(sorted((Fraction(a, den), Fraction(b, den), k) for a, b, k in numerators))
    assert tuple(sorted((x, y, k) for (x, y), k in merged.items())) == points


def _in_group(sim, group) -> bool:
    (a, b), reflect, _ = sim
    if group == "proper":
        return not reflect
    if group == "homothety":
        return not reflect and b == 0 and a > 0
    return True


@settings(max_examples=300, deadline=None)
@given(configurations(min_size=2, max_size=6), similarities, st.sampled_from(["proper", "homothety"]),
       st.randoms(use_true_random=False))
def test_a_form_of_a_smaller_group_is_kept_exactly_by_that_group(config, sim, group, rng):
    """Up to proper similarities (common chirality) or to homotheties (a global
    compass): an image by a similarity of the group has the same form; an image
    by another has the same form only if some similarity of the group maps the
    configuration onto it (the configuration's own symmetry)."""
    image = [apply(sim, p) for p in config]
    rng.shuffle(image)
    same = canonical_form(image, group=group) == canonical_form(config, group=group)
    if _in_group(sim, group):
        assert same
    if len(set(config)) > 1:
        found = canonical(config, group=group)[1], canonical(image, group=group)[1]
        assert found[0] is not None and _in_group(found[0], group) and _in_group(found[1], group)
        from gatherlab.geometry.canonical import labelled_similarity

        mapped = labelled_similarity(config, [0] * len(config), image, [0] * len(image), group)
        assert (mapped is not None) == same
        if mapped is not None:
            s, perm = mapped
            assert _in_group(s, group) and all(apply(s, p) == image[perm[i]] for i, p in enumerate(config))


def test_a_mirror_image_and_a_turn_are_other_classes_in_the_smaller_groups():
    tri = [(Fraction(0), Fraction(0)), (Fraction(3), Fraction(0)), (Fraction(1), Fraction(2))]
    mirror = [(x, -y) for x, y in tri]
    turned = [(-y, x) for x, y in tri]
    assert canonical_form(mirror) == canonical_form(tri) == canonical_form(turned)
    assert canonical_form(mirror, group="proper") != canonical_form(tri, group="proper")
    assert canonical_form(turned, group="proper") == canonical_form(tri, group="proper")
    assert canonical_form(turned, group="homothety") != canonical_form(tri, group="homothety")
    moved = [(2 * x + 7, 2 * y - 1) for x, y in tri]
    assert canonical_form(moved, group="homothety") == canonical_form(tri, group="homothety")
