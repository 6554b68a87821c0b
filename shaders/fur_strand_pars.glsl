// fur_strand_pars.glsl: the shape of a strand bent by the wind, for every
// stage that places fur on its strand (the shell and fin vertices, the march).
// Mirrored in numpy by furscene.fur.strand.bend_offsets.
//
// The strand leaves the skin along the normal n and bends towards the wind's
// tangential direction w with constant curvature: its direction at arc
// length u*L is cos(theta u) n + sin(theta u) w, so
//     offset(h) = L * [ sin(theta h) / theta * n + (1 - cos(theta h)) / theta * w ].
// Every layer keeps its arc length h*L from the skin, and equal arcs of a
// circle have equal chords, so the spacing between consecutive layers is
// the same everywhere along the strand: it bends, it does not stretch.

// The offset at height h along n (x) and along w (y), in fur lengths, for
// tip angle theta, from s = sin(theta h) and omc = 1 - cos(theta h) (the
// march steps both down the layers by a rotation instead of evaluating them).
vec2 bend_offsets_sc(float theta, float h, float s, float omc)
{
    // below FUR_THETA_SERIES the series of sin(x)/x and (1 - cos x)/x: no 0/0
    if (theta < FUR_THETA_SERIES) return vec2(h, 0.5 * theta * h * h);
    return vec2(s / theta, omc / theta);
}

// The same, evaluated: 1 - cos as 2 sin^2 of the half angle, without cancellation.
vec2 bend_offsets(float theta, float h)
{
    float s = sin(0.5 * theta * h);
    return bend_offsets_sc(theta, h, sin(theta * h), 2.0 * s * s);
}
