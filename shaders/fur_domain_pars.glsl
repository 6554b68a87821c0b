// fur_domain_pars.glsl: the even fur domain. The solid fur lattice is
// evaluated at R q, with R a fixed rotation whose rows (the lattice's wave
// directions in object space) are at least 47 degrees from every coordinate
// axis, so no axis-aligned face cuts the lattice straight (no rows of hairs
// along the axes). The same matrix as furscene.fur.domain.DOMAIN_ROTATION
// (tests/test_assets.py compares them).

// column-major: the columns of R
const mat3 FUR_DOMAIN_ROTATION = mat3(
    -0.6751054995, 0.6618702373, 0.3258225799,
    -0.3293164736, -0.6655929184, 0.6697288460,
    0.6601387921, 0.3448388840, 0.6673102122);

// object-space point or direction -> the lattice's frame
vec3 fur_domain_point(vec3 q)
{
    return FUR_DOMAIN_ROTATION * q;
}

// a gradient (or offset) in the lattice's frame -> object space
vec3 fur_domain_back(vec3 g)
{
    return g * FUR_DOMAIN_ROTATION;   // transpose(R) * g
}
