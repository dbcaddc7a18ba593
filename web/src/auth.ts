// Logins (the server's /api/v1/auth routes). The session is an HttpOnly
// cookie the page never sees; these calls only ask who we are, log in (or
// make the first admin) and log out. URLs are absolute so that a deep link
// such as /runs/12/report asks the API, not a page.

export type Role = "viewer" | "operator" | "admin";

export interface Session {
  authenticated: boolean;
  setup_required: boolean;
  estop_requires_login: boolean;
  user?: string;
  role?: Role;
  expires_utc?: string;
}

/** The problem's detail (RFC 9457), else the status text. */
export async function problemText(res: Response): Promise<string> {
  try {
    const body = (await res.json()) as { detail?: string; error?: string };
    return body.detail ?? body.error ?? res.statusText;
  } catch {
    return `${res.status} ${res.statusText}`;
  }
}

export async function fetchSession(): Promise<Session> {
  const res = await fetch("/api/v1/auth/session", { credentials: "same-origin" });
  if (!res.ok) throw new Error(await problemText(res));
  const body: unknown = await res.json().catch(() => null);
  if (typeof body !== "object" || body === null || typeof (body as Session).authenticated !== "boolean")
    throw new Error("the server's session answer is not what this dashboard understands");
  return body as Session;
}

async function postJson(path: string, body: unknown): Promise<Response> {
  return fetch(path, {
    method: "POST",
    credentials: "same-origin",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
  });
}

/** "" on success, else why it failed. */
export async function logIn(user: string, password: string): Promise<string> {
  const res = await postJson("/api/v1/auth/login", { user, password });
  return res.ok ? "" : problemText(res);
}

export async function setUp(secret: string, user: string, password: string): Promise<string> {
  const res = await postJson("/api/v1/auth/setup", { secret, user, password });
  return res.ok ? "" : problemText(res);
}

export async function logOut(): Promise<void> {
  await fetch("/api/v1/auth/logout", { method: "POST", credentials: "same-origin" });
}
