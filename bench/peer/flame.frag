#version 450
// The chapter's flame shader ported by hand to GLSL 4.50, used only as the
// peer workload for `scripts/bench.sh` (glslangValidator parse + validate).
layout(location = 0) in vec4 uv;
layout(location = 0) out vec4 color;
layout(set = 0, binding = 0) uniform Params { float time; };
layout(set = 0, binding = 1) uniform sampler2D permutetex;
layout(set = 0, binding = 2) uniform sampler2D noisetex;
layout(set = 0, binding = 3) uniform sampler2D depthtex;

float abs_(float x) { return x < 0.0 ? -x : x; }

float fastspline(float x) {
    float t0 = x * 2.0;
    float r0 = 0.8 + t0 * (-0.45 + t0 * (-0.8 + t0 * (0.55)));
    float t1 = (x - 0.5) * 2.0;
    float r1 = 0.1 + t1 * (-0.4 + t1 * (0.55 + t1 * (-0.25)));
    return x < 0.5 ? r0 : r1;
}

vec3 rotate30scale2(vec3 x) {
    return vec3(x.x * 2.0 * 0.866, x.x * 2.0 * 0.5, 0.0) + vec3(x.y * 2.0 * (-0.5), x.y * 2.0 * 0.866, 0.0);
}

float noise3D(vec3 T, vec3 L1offset, float L1weight, vec3 L2offset, float L2weight) {
    float L1 = texture(noisetex, (T + L1offset).xy).x;
    float L2 = texture(noisetex, (T + L2offset).xy).x;
    float N = L2 * L2weight + L1 * L1weight;
    return abs_(N - 0.5);
}

float lookup_olddepth() {
    vec4 dtex = texture(depthtex, gl_FragCoord.xy / 1024.0);
    return dtex.x + dtex.y / 256.0 + dtex.z / (256.0 * 256.0);
}

void main() {
    float u = uv.x;
    float v = uv.y;
    float framediff = time * 0.2;
    vec3 T = vec3(u, v + framediff, 0.0);
    const float freqscale = 16.0;
    T = T * (vec3(freqscale, freqscale / 2.0, 0.0) * vec3(1.0 / 64.0, 1.0 / 64.0, 0.0));
    const float changerate = 6.0;
    float timeval = time * changerate;
    float timerem = timeval - floor(timeval);
    float timebase = floor(timeval);
    float L1weight = 1.0 - timerem;
    float L2weight = timerem;
    float ocoord1 = timebase / 64.0 + 1.0 / 128.0;
    float ocoord2 = ocoord1 + 1.0 / 64.0;
    vec3 L1offset = texture(permutetex, vec2(ocoord1, 1.0 / 128.0)).rgb;
    vec3 L2offset = texture(permutetex, vec2(ocoord2, 1.0 / 128.0)).rgb;
    float turb;
    turb = noise3D(T, L1offset, L1weight, L2offset, L2weight);
    T = rotate30scale2(T);
    turb = turb + 0.5 * noise3D(T, L1offset, L1weight, L2offset, L2weight);
    T = rotate30scale2(T);
    turb = turb + 0.25 * noise3D(T, L1offset, L1weight, L2offset, L2weight);
    T = rotate30scale2(T);
    turb = turb + 0.125 * noise3D(T, L1offset, L1weight, L2offset, L2weight);
    float turbscale = 0.5 + 0.7 * (1.0 - v);
    float x = (1.0 / sqrt(v)) * (abs_(2.0 * u - 1.0) + turbscale * turb);
    float edgedensity = 12.5 * fastspline(clamp(x, 0.0, 1.0));
    float FlameTemperature = 0.6;
    vec3 FlameColor = vec3(1.0, FlameTemperature, FlameTemperature - 0.2);
    vec3 edgecolor = FlameColor * edgedensity;
    float indensity = (2.85 * turb + 0.55) + v * 0.35;
    vec3 incolr = FlameColor * indensity;
    vec3 flamecolor = edgedensity > indensity ? incolr : edgecolor;
    float density = edgedensity > indensity ? indensity : edgedensity;
    flamecolor = clamp(flamecolor, 0.0, 1.0);
    density = clamp(density, 0.0, 1.0);
    const float depthscale = 0.002;
    const float flamethickness = depthscale;
    const float depthperturb = 1.75 * depthscale;
    const float edgeperturb = 3.5 * depthscale;
    float olddepth = lookup_olddepth();
    float depth = gl_FragCoord.z;
    depth = depth + depthperturb * turb + edgeperturb * abs_(u - 0.5);
    float atten = (olddepth - depth) / flamethickness;
    color = vec4(flamecolor, density * min(atten, 1.0));
}
