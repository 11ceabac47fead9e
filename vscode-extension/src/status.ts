// The status bar's text: the cost of the shader under the cursor against
// the profile's limits (the `rtsl/cost` answer).

export interface StageCost {
  instructions: number;
  temporaries: number;
  interpolants: number;
  textures: number;
}

export interface Limits {
  instructions?: number;
  temporaries?: number;
  interpolants?: number;
  textures?: number;
}

export interface ShaderCost {
  shader: string;
  cost: { vertex: StageCost; fragment: StageCost };
}

export interface Status {
  text: string;
  tooltip: string;
  /** A figure is over its limit. */
  over: boolean;
}

function of(n: number, limit: number | undefined): string {
  return limit === undefined ? `${n}` : `${n}/${limit}`;
}

function stageOver(c: StageCost, l: Limits): boolean {
  return (["instructions", "temporaries", "interpolants", "textures"] as const).some(
    (k) => l[k] !== undefined && c[k] > (l[k] as number),
  );
}

function stageLine(name: string, c: StageCost, l: Limits): string {
  return (
    `${name}: ${of(c.instructions, l.instructions)} instructions, ${of(c.temporaries, l.temporaries)} temporaries, ` +
    `${of(c.interpolants, l.interpolants)} interpolants, ${of(c.textures, l.textures)} textures`
  );
}

export function statusText(
  s: ShaderCost,
  profile: string,
  limits: { vertex: Limits; fragment: Limits } = { vertex: {}, fragment: {} },
): Status {
  const v = s.cost.vertex;
  const f = s.cost.fragment;
  const over = stageOver(v, limits.vertex) || stageOver(f, limits.fragment);
  const text =
    `${over ? "$(warning) " : ""}${s.shader} · ${profile} · ` +
    `V ${of(v.instructions, limits.vertex.instructions)} · F ${of(f.instructions, limits.fragment.instructions)}`;
  const tooltip = [
    `${s.shader} on ${profile}`,
    stageLine("vertex", v, limits.vertex),
    stageLine("fragment", f, limits.fragment),
  ].join("\n");
  return { text, tooltip, over };
}
