// A small ray tracer in GLSL Sandbox style: two spheres on a checkered plane, one
// light, hard shadows. The camera circles with time.
#ifdef GL_ES
precision highp float;
#endif

uniform float time;
uniform vec2 resolution;

const float INF = 1.0 / 0.0;

float sphere(vec3 ro, vec3 rd, vec4 s) {
	vec3 oc = ro - s.xyz;
	float b = dot(oc, rd);
	float c = dot(oc, oc) - s.w * s.w;
	float h = b * b - c;
	if (h < 0.0) return INF;
	float t = -b - sqrt(h);
	return t > 1e-3 ? t : INF;
}

float plane(vec3 ro, vec3 rd) {
	float t = -ro.y / rd.y;
	return t > 1e-3 ? t : INF;
}

vec4 spheres[2];

float scene(vec3 ro, vec3 rd, out vec3 n, out vec3 albedo) {
	float best = INF;
	for (int i = 0; i < 2; i++) {
		float t = sphere(ro, rd, spheres[i]);
		if (t < best) {
			best = t;
			n = normalize(ro + t * rd - spheres[i].xyz);
			albedo = i == 0 ? vec3(0.9, 0.2, 0.2) : vec3(0.2, 0.4, 0.9);
		}
	}
	float tp = plane(ro, rd);
	if (tp < best) {
		best = tp;
		n = vec3(0.0, 1.0, 0.0);
		vec3 p = ro + tp * rd;
		float check = mod(floor(p.x) + floor(p.z), 2.0);
		albedo = mix(vec3(0.3), vec3(0.8), check);
	}
	return best;
}

void main(void) {
	spheres[0] = vec4(-0.6, 0.5, 0.0, 0.5);
	spheres[1] = vec4(0.6, 0.7, 0.3, 0.7);
	vec2 uv = (2.0 * gl_FragCoord.xy - resolution) / resolution.y;
	float a = 0.3 * time;
	vec3 ro = vec3(4.0 * sin(a), 1.5, 4.0 * cos(a));
	vec3 forward = normalize(vec3(0.0, 0.5, 0.0) - ro);
	vec3 right = normalize(cross(forward, vec3(0.0, 1.0, 0.0)));
	vec3 up = cross(right, forward);
	vec3 rd = normalize(uv.x * right + uv.y * up + 1.8 * forward);
	vec3 n, albedo;
	float t = scene(ro, rd, n, albedo);
	vec3 color = vec3(0.55, 0.7, 0.9) * (1.0 - 0.3 * uv.y);
	if (t < INF) {
		vec3 p = ro + t * rd;
		vec3 light = normalize(vec3(0.6, 1.0, 0.4));
		vec3 sn, salbedo;
		float shadow = scene(p + 1e-3 * n, light, sn, salbedo) < INF ? 0.2 : 1.0;
		color = albedo * (0.15 + 0.85 * shadow * max(dot(n, light), 0.0));
	}
	gl_FragColor = vec4(sqrt(color), 1.0);
}
