/** The audio upload with progress: fetch cannot report upload progress, XMLHttpRequest can. */

import { authHeaders, ApiError, type Schemas } from "./client";

export type AudioInfo = Schemas<"audio">["AudioInfo"];

export function uploadAudio(file: File, onProgress: (fraction: number) => void): Promise<AudioInfo> {
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open("POST", "/api/audio/v1/audio");
    for (const [k, v] of Object.entries(authHeaders())) xhr.setRequestHeader(k, v);
    xhr.upload.onprogress = (e) => {
      if (e.lengthComputable) onProgress(e.loaded / e.total);
    };
    xhr.onload = () => {
      let body: unknown = null;
      try {
        body = JSON.parse(xhr.responseText);
      } catch {
        /* a non-JSON answer is reported by status below */
      }
      if (xhr.status === 200 || xhr.status === 201) resolve(body as AudioInfo);
      else reject(new ApiError(xhr.status, (body ?? { title: xhr.statusText }) as ApiError["problem"]));
    };
    xhr.onerror = () => reject(new ApiError(0, { title: "network error" }));
    const form = new FormData();
    form.append("file", file, file.name);
    xhr.send(form);
  });
}
