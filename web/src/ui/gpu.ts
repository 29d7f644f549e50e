/** Whether this browser draws in software (SwiftShader, llvmpipe): no GPU to lean on. Headless browsers and
 *  remote desktops often are; there every canvas the GPU path would draw costs CPU the planner needs too. */

let cached: boolean | null = null;

export function softwareGl(): boolean {
  if (cached === null) cached = probe();
  return cached;
}

/** The unmasked renderer string of a throwaway WebGL context, which is then released. */
function probe(): boolean {
  const canvas = document.createElement("canvas");
  const gl = canvas.getContext("webgl2") ?? canvas.getContext("webgl");
  if (!gl) return true;
  const info = gl.getExtension("WEBGL_debug_renderer_info");
  const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  gl.getExtension("WEBGL_lose_context")?.loseContext();
  return isSoftwareRenderer(name);
}

export function isSoftwareRenderer(name: string): boolean {
  return /swiftshader|llvmpipe|softpipe|software|microsoft basic render/i.test(name);
}
